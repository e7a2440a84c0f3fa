// d2m beats SONG: one beat time in seconds per line (offline tracker).
#include <cstdio>

#include "commands.hpp"
#include "offline/beat_tracker.hpp"

namespace d2m::cli {

void add_beats(CLI::App& app) {
  auto* cmd = app.add_subcommand("beats", "Print the beat times of a song, one per line, in seconds");
  static std::string song;
  cmd->add_option("song", song, "Audio file (WAV, FLAC, OGG, AIFF)")->required();
  cmd->callback([] {
    const BeatResult r = track_beats(onset_curve_of_file(song));
    if (r.silent) {
      std::fprintf(stderr, "d2m: %s: no beats: the signal is silent or has no onsets\n", song.c_str());
      return;
    }
    for (double b : r.beats) std::printf("%.3f\n", b);
    std::fprintf(stderr, "%zu beats, tempo %.1f bpm\n", r.beats.size(), r.tempo_bpm);
  });
}

}  // namespace d2m::cli
