// d2m dance SONG -o DANCE.bvh: the offline synthesis of paper section 4.
#include <cstdio>
#include <optional>
#include <filesystem>
#include <fstream>
#include <ostream>

#include "commands.hpp"
#include "tempo_range.hpp"
#include "offline/dance/dance_synthesis.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/core/atomic_file.hpp"
#include "rt/motion/bvh_export.hpp"
#include "rt/motion/humanoid_clip.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/core/error.hpp"

namespace d2m::cli {

void add_dance(CLI::App& app) {
  auto* cmd = app.add_subcommand("dance", "Make a dance for a song: BVH at the library's frame rate, frame 0 at music time 0");
  static std::string song, out, report, motions, selection = "matched";
  static DanceOptions opt;
  static int variations = 1;
  static std::optional<double> fps;
  static std::string beats_file, units = "source";
  static double out_fps = 0;
  cmd->add_option("song", song, "Audio file (WAV, FLAC, OGG, MP3, AIFF; AAC / M4A and other formats through FFmpeg)")->required();
  cmd->add_option("-o,--output", out, "Output BVH (with --variations N: NAME_1.bvh ... NAME_N.bvh)")->required();
  cmd->add_option("--motions", motions, "Motion library: a .d2mdb file, a folder of BVH clips, or builtin (the procedural dancer); default: the CMU salsa capture shipped with d2m");
  cmd->add_option("--fps", fps, "True frame rate of the BVH clips given with --motions")->check(finite_range(1.0, 10000.0));
  cmd->add_option("--beats", beats_file, "Dance to these beat times (seconds, first column of each line) instead of the tracked ones")
      ->check(CLI::ExistingFile);
  cmd->add_option("--units", units, "Units of the BVH: m, cm, or source (the library's)")->check(CLI::IsMember({"m", "cm", "source"}))->capture_default_str();
  static std::string rig = "humanoid";
  cmd->add_option("--rig", rig, "Skeleton of the BVH: humanoid (the VRM / Unity bones in a T-pose rest, in metres) or source (the library's own rig)")
      ->check(CLI::IsMember({"humanoid", "source"}))->capture_default_str();
  cmd->add_option("--out-fps", out_fps, "Frame rate of the BVH (default: the library's), resampled")->check(finite_range(1.0, 1000.0));
  cmd->add_option("--report", report, "Write a JSON report of the chosen pieces");
  cmd->add_option("--seed", opt.seed, "Seed: near-equal choices are drawn with it")->capture_default_str();
  cmd->add_option("--variations", variations, "Write this many different dances")->check(CLI::Range(1, 100));
  static bool no_foot_lock = false, no_contrast = false;
  cmd->add_flag("--no-foot-lock", no_foot_lock, "Do not pin planted feet (for comparison)");
  cmd->add_flag("--no-contrast", no_contrast, "Do not hold before sharp rises of intensity (for comparison)");
  cmd->add_option("--selection", selection, "matched (the method) or random (the paper's control)")
      ->check(CLI::IsMember({"matched", "random"}))
      ->capture_default_str();
  static BarPointerConfig tempo;
  add_tempo_range(cmd, tempo.min_bpm, tempo.max_bpm);
  cmd->callback([] {
    check_tempo_range(tempo.min_bpm, tempo.max_bpm);
    const MotionDatabase db = open_motion_library(motions, fps);
    MusicAnalysis music = analyze_music(song, {}, tempo);
    if (!beats_file.empty()) {
      std::ifstream in(beats_file);
      std::vector<double> beats;
      std::string line;
      int number = 0;
      while (std::getline(in, line)) {
        ++number;
        if (line.empty() || line[0] == '#') continue;
        try {
          beats.push_back(std::stod(line));
        } catch (const std::exception&) {
          throw InputError(beats_file + ":" + std::to_string(number) + ": not a time in seconds");
        }
        if (beats.size() > 1 && beats.back() <= beats[beats.size() - 2])
          throw InputError(beats_file + ":" + std::to_string(number) + ": beat times must increase");
      }
      if (beats.size() < 4) throw InputError(beats_file + ": fewer than 4 beats");
      music.beats = beats;
      music.silent = false;
    }
    if (music.silent) std::fprintf(stderr, "d2m: %s has no beats (silent?): the dance will not follow a beat\n", song.c_str());
    opt.random_selection = selection == "random";
    opt.foot_lock = !no_foot_lock;
    opt.contrast = !no_contrast;
    const std::uint32_t first_seed = opt.seed;
    for (int v = 0; v < variations; ++v) {
      DanceOptions o = opt;
      o.seed = first_seed + static_cast<std::uint32_t>(v);
      const Dance dance = synthesize_dance(db, music, o);
      std::filesystem::path path = out;
      if (variations > 1) path.replace_filename(path.stem().string() + "_" + std::to_string(v + 1) + path.extension().string());
      write_bvh_file(path.string(), export_clip(rig == "humanoid" ? humanoid_clip(dance.motion) : dance.motion, {parse_units(units), out_fps}));
      if (!report.empty()) {
        std::filesystem::path rp = report;
        if (variations > 1) rp.replace_filename(rp.stem().string() + "_" + std::to_string(v + 1) + rp.extension().string());
        const std::string text = dance_report_json(db, music, dance);
        write_file_atomically(rp.string(), [&](std::ostream& os) { os << text << '\n'; });
      }
      size_t locked = 0, seams = 0;
      for (const auto& st : dance.steps) locked += st.beat_locked, seams += st.seam;
      std::printf("%s: %.1f s at %.0f fps, %zu pieces (%zu beat-locked, %zu seams)\n", path.string().c_str(),
                  dance.motion.duration_s(), dance.motion.fps(), dance.steps.size(), locked, seams);
    }
  });
}

}  // namespace d2m::cli
