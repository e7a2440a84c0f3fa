// d2m demo-song: the built-in song with its ground truth.
#include <cstdio>

#include "commands.hpp"
#include "offline/music/demo_song.hpp"

namespace d2m::cli {

void add_demo_song(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo-song", "Write the built-in demo song (WAV) with its beats, bars and sections");
  static std::string out;
  static DemoSongSpec spec;
  cmd->add_option("-o,--output", out, "Output WAV; .beats, .bars and .json are written beside it")->required();
  cmd->add_option("--bpm", spec.bpm, "Tempo")->check(CLI::Range(40.0, 240.0))->capture_default_str();
  cmd->add_option("--seed", spec.seed, "Seed for the melody")->capture_default_str();
  cmd->callback([] {
    const DemoSong song = generate_demo_song(spec);
    write_demo_song(out, song);
    std::printf("%s: %.1f s, %zu beats at %.1f bpm, form", out.c_str(), static_cast<double>(song.samples.size()) / song.rate,
                song.beats.size(), spec.bpm);
    for (const auto& s : song.sections) std::printf(" %c", s.label);
    std::printf("\n");
  });
}

}  // namespace d2m::cli
