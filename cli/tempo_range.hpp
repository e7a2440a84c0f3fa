#pragma once
// --min-bpm / --max-bpm: the tempi the beat tracker considers, as madmom's trackers take them. For a user
// who knows where a song lies, which the music alone may not say: a slow ballad the tracker would take at
// twice its tempo, a set that stays between 118 and 132 bpm.
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "offline/music/bar_beat_tracker.hpp"

namespace d2m::cli {

inline void add_tempo_range(CLI::App* cmd, double& min_bpm, double& max_bpm) {
  cmd->add_option("--min-bpm", min_bpm, "Slowest tempo the beat tracker considers")->check(finite_range(kSlowestUserBpm, kFastestUserBpm))->capture_default_str();
  cmd->add_option("--max-bpm", max_bpm, "Fastest tempo the beat tracker considers")->check(finite_range(kSlowestUserBpm, kFastestUserBpm))->capture_default_str();
}

inline void check_tempo_range(double min_bpm, double max_bpm) {
  if (const std::string why = tempo_range_problem(min_bpm, max_bpm); !why.empty()) throw InputError("--min-bpm / --max-bpm: " + why);
}

}  // namespace d2m::cli
