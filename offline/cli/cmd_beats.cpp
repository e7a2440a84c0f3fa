// d2m beats SONG: one beat time in seconds per line (offline tracker).
#include <cstdio>

#include "commands.hpp"
#include <algorithm>
#include <vector>

#include "offline/beat_tracker.hpp"
#include "rt/audio_file.hpp"
#include "rt/online_beat_tracker.hpp"

namespace d2m::cli {

void add_beats(CLI::App& app) {
  auto* cmd = app.add_subcommand("beats", "Print the beat times of a song, one per line, in seconds");
  static std::string song;
  static bool online = false;
  cmd->add_option("song", song, "Audio file (WAV, FLAC, OGG, AIFF)")->required();
  cmd->add_flag("--online", online, "Run the causal live tracker in freewheel: each beat as committed before it happened");
  cmd->callback([] {
    if (online) {
      const OnlineBeatConfig cfg;
      OnlineBeatTracker tracker(cfg);
      AudioFileReader reader(song, cfg.sample_rate);
      std::vector<float> hop(static_cast<size_t>(cfg.hop));
      MusicEvent e;
      size_t n = 0;
      for (;;) {
        const size_t got = reader.read(hop.data(), hop.size());
        if (got == 0) break;
        std::fill(hop.begin() + static_cast<long>(got), hop.end(), 0.0f);
        if (tracker.process(hop.data(), &e)) std::printf("%.3f\n", e.time_s), ++n;
      }
      std::fprintf(stderr, "%zu beats committed online, tempo %.1f bpm, latency %d samples\n", n, tracker.bpm(), tracker.latency_samples());
      return;
    }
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
