// d2m demo: the main job on built-in defaults, and the viewer on it when there is a display.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <ostream>

#include "builtin_files.hpp"
#include "commands.hpp"
#include "stage_cues.hpp"
#include "stage_commands.hpp"
#include "offline/dance/dance_synthesis.hpp"
#include "offline/music/demo_song.hpp"
#include "offline/motion/motion_analysis.hpp"
#include "offline/motion/motion_library.hpp"
#include "offline/plots/motion_plot.hpp"
#include "offline/music/music_analysis.hpp"
#include "offline/plots/music_plot.hpp"
#include "offline/plots/pose_render.hpp"
#include "rt/core/atomic_file.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "viewer/playback.hpp"
#include "viewer/viewer_window.hpp"

namespace d2m::cli {
namespace fs = std::filesystem;

void add_demo(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", stage_about("demo"));
  static std::string dir = "d2m-demo";
  static bool no_view = false;
  cmd->add_option("-o,--output", dir, "Output folder")->capture_default_str();
  cmd->add_flag("--no-view", no_view, "Write the files and a screenshot, but do not open the viewer");
  static std::string avatar = "default";
  cmd->add_option("--avatar", avatar, "The character: default (the project's mannequin), sticks (the bones), or a .vrm / .glb avatar")
      ->capture_default_str();
  cmd->callback([] {
    // The built-in song, danced by the default library: BVH, report, a filmstrip of the dance, the
    // analysis figures and a screenshot; then the viewer plays the dance with the song, if there is a
    // display.
    const auto character = viewer::load_avatar(avatar);  // a bad avatar stops the demo before any work
    ensure_dir(dir);
    const fs::path out(dir);
    const std::string song = (out / "demo-song.wav").string();
    write_demo_song(song, generate_demo_song({}));
    const MusicAnalysis a = analyze_music(song);
    plot_music_analysis(a, (out / "music-figures").string());
    std::printf("demo song: %.1f s, %.1f bpm, %zu beats, segments", a.duration_s, a.tempo_bpm, a.beats.size());
    for (const auto& seg : a.segments) std::printf(" %s", seg.label.c_str());
    std::printf(" -> %s\n", song.c_str());
    // Real capture by default; the procedural dancer only if the shipped library is missing.
    MotionDatabase db;
    if (const auto lib = default_library_dir()) {
      db = open_motion_library("");
      LibrarySources src;
      src.paths = {*lib + "/" + db.clips.front().name + ".bvh.gz"};
      const auto first = load_clips(src).front().clip;
      const std::string png = (out / (first.name + "_motion.png")).string();
      plot_motion_analysis(analyze_motion(first, first.fps()), first.fps(), first.name, png);
      std::printf("motion library: %s, %zu clips; motion analysis figure of %s -> %s\n", lib->c_str(), db.clips.size(),
                  first.name.c_str(), png.c_str());
    } else {
      std::fprintf(stderr, "d2m: the default motion library (data/motions/cmu-salsa) is missing: dancing the built-in dancer\n");
      write_builtin(dir, true);
      db = load_motion_db((out / "builtin.d2mdb").string());
    }
    const Dance dance = synthesize_dance(db, a, {});
    write_bvh_file((out / "demo-dance.bvh").string(), dance.motion);
    const std::string report = dance_report_json(db, a, dance);
    write_file_atomically((out / "demo-dance.json").string(), [&](std::ostream& o) { o << report << '\n'; });
    std::vector<double> times;
    for (size_t i = 0; i < 8 && i < a.beats.size(); ++i) times.push_back(a.beats[std::min(a.beats.size() - 1, 8 + 2 * i)] - (i % 2 ? 0.25 : 0.0));
    render_filmstrip(dance.motion, times, (out / "demo-dance.png").string());
    std::printf("dance: %s (%zu pieces), report %s, filmstrip %s\n", (out / "demo-dance.bvh").c_str(), dance.steps.size(),
                (out / "demo-dance.json").c_str(), (out / "demo-dance.png").c_str());
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display) {
      std::printf("no display: no screenshot and no viewer (under xvfb-run you get the screenshot; on a desktop, the dance)\n");
      return;
    }
    viewer::WindowOptions wo;
    wo.title = "d2m demo";
    wo.character = character;
    // The screenshot is the stage picture: the character under the stage lights, no HUD.
    wo.look = viewer::Look::Stage;
    wo.background = parse_background("default", wo.look);
    wo.hud = false;  // h shows it
    wo.cues = song_cues(a);
    const double at = a.beats.size() > 16 ? a.beats[16] : 8.0;
    viewer::save_screenshot(dance.motion, at, (out / "demo-view.png").string(), wo);
    std::printf("screenshot: %s (at %.2f s)\n", (out / "demo-view.png").c_str(), at);
    if (no_view) return;
    std::printf("viewer: space pause, left/right seek, c camera, h HUD, f full screen, q quit\n");
    std::fflush(stdout);
    viewer::play(dance.motion, song, wo);
  });
}

}  // namespace d2m::cli
