#pragma once
// --min-bpm / --max-bpm: the tempi the beat tracker considers, as madmom's trackers take them. For a user
// who knows where a song lies, which the music alone may not say: a slow ballad the tracker would take at
// twice its tempo, a set that stays between 118 and 132 bpm.
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "rt/beat/bar_pointer.hpp"

namespace d2m::cli {

// Bounds of the range: the state space grows with the slowest period, and with it the live callback's work.
inline constexpr double kSlowestBpm = 40, kFastestBpm = 240;

inline void add_tempo_range(CLI::App* cmd, double& min_bpm, double& max_bpm) {
  cmd->add_option("--min-bpm", min_bpm, "Slowest tempo the beat tracker considers")->check(finite_range(kSlowestBpm, kFastestBpm))->capture_default_str();
  cmd->add_option("--max-bpm", max_bpm, "Fastest tempo the beat tracker considers")->check(finite_range(kSlowestBpm, kFastestBpm))->capture_default_str();
}

// A range narrower than 10 % leaves no room for a song's own drift.
inline void check_tempo_range(double min_bpm, double max_bpm) {
  if (!(max_bpm >= 1.1 * min_bpm))
    throw InputError("--min-bpm " + num(min_bpm) + " and --max-bpm " + num(max_bpm) + ": the fastest tempo must be at least 10 % above the slowest");
}

}  // namespace d2m::cli
