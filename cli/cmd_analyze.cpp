// d2m analyze SONG: beats, downbeats, structure and intensity as JSON, and the paper's figures.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>

#include "commands.hpp"
#include "tempo_range.hpp"
#include "offline/formats/analysis_json.hpp"
#include "offline/music/music_analysis.hpp"
#include "offline/plots/music_plot.hpp"
#include "offline/music/onset_curve.hpp"
#include "rt/core/atomic_file.hpp"

namespace d2m::cli {

void add_analyze(CLI::App& app) {
  auto* cmd = app.add_subcommand("analyze", "Analyse a song: tempo, beats, downbeats, segments, intensity");
  static std::string song, json_out, plots;
  cmd->add_option("song", song, "Audio file (WAV, FLAC, OGG, MP3, AIFF; AAC / M4A and other formats through FFmpeg)")->required();
  cmd->add_option("--json", json_out, "Write the analysis as JSON here (default: print a summary)");
  cmd->add_option("--plots", plots, "Write the paper's Fig. 2 and the onset figure into this folder");
  static BarPointerConfig tempo;
  add_tempo_range(cmd, tempo.min_bpm, tempo.max_bpm);
  cmd->callback([] {
    check_tempo_range(tempo.min_bpm, tempo.max_bpm);
    const bool tty = ::isatty(2);
    auto progress = [tty](double f) {
      if (!tty) return;
      const int w = static_cast<int>(f * 40);
      std::fprintf(stderr, "\r[%-40s] %3d%%", std::string(static_cast<size_t>(w), '#').c_str(), static_cast<int>(f * 100));
      if (f >= 1.0) std::fprintf(stderr, "\n");
    };
    MusicAnalysis a = analyze_music(song, progress, tempo);
    if (!plots.empty()) a.onsets = onset_curve_of_file(song);  // its own read: only the figure needs it
    if (!json_out.empty()) {
      const auto j = analysis_json(a);
      write_file_atomically(json_out, [&](std::ostream& o) { o << j.dump(1) << '\n'; });
    }
    if (!plots.empty()) plot_music_analysis(a, plots);
    if (a.silent) {
      std::printf("%s: %.1f s, silent: no beats\n", song.c_str(), a.duration_s);
      return;
    }
    std::printf("%s: %.1f s, %.1f bpm, %zu beats, %zu downbeats (%d a bar), segments:", song.c_str(), a.duration_s, a.tempo_bpm,
                a.beats.size(), a.downbeats.size(), a.meter);
    for (const auto& s : a.segments) std::printf(" %s[%.1f-%.1f %.0fdB]", s.label.c_str(), s.start_s, s.end_s, s.intensity_db);
    std::printf("\n");
    const auto repeats = std::count_if(a.bars.begin(), a.bars.end(), [](const MusicBar& b) { return b.repeats >= 0; });
    std::printf("%zu bars, %ld of them repeat an earlier bar\n", a.bars.size(), static_cast<long>(repeats));
  });
}

}  // namespace d2m::cli
