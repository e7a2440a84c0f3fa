// d2m view DANCE.bvh: watch a dance, in sync with its song (the audio clock is the master), or render it
// headless to a screenshot or a folder of frames.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "stage_cues.hpp"
#include "stage_commands.hpp"
#include "offline/formats/bvh_reader.hpp"
#include "rt/audio/audio_file.hpp"
#include "rt/audio/audio_player.hpp"
#include "rt/core/atomic_file.hpp"
#include "rt/core/error.hpp"
#include "rt/motion/humanoid.hpp"
#include "viewer/clip_sampler.hpp"
#include "viewer/playback.hpp"
#include "viewer/troupe.hpp"
#include "viewer/viewer_window.hpp"

namespace d2m::cli {

namespace {

// The drawn figure's joints on screen: the humanoid's bones of the character, or the skeleton's joints.
std::string track_rows(const viewer::ViewerWindow& win, int frame, double t) {
  std::string out;
  char line[160];
  auto row = [&](const char* name, const Eigen::Vector3d& p) {
    const Eigen::Vector2d s = win.renderer().project(p);
    std::snprintf(line, sizeof line, "%d,%.4f,%s,%.1f,%.1f\n", frame, t, name, s.x(), s.y());
    out += line;
  };
  const viewer::Renderer& r = win.renderer();
  if (r.drawing_character()) {
    for (int b = 0; b < kHumanBones; ++b) row(human_bone_name(static_cast<HumanBone>(b)), r.character_pose().bones[static_cast<size_t>(b)]);
  } else {
    for (size_t j = 0; j < r.joint_positions().size(); ++j) row(r.skeleton().joints[j].name.c_str(), r.joint_positions()[j]);
  }
  return out;
}

}  // namespace

void add_view(CLI::App& app) {
  auto* cmd = app.add_subcommand("view", stage_about("view"));
  static std::string bvh, audio, screenshot, frames_dir;
  static double at = 0, fps = 30, motion_fps = 0, duration = 0;
  static bool fullscreen = false, no_hud = false;
  static int monitor = 0, width = 1280, height = 720;
  static std::vector<std::string> more_bvh;
  static int dancers = 1;
  static bool unison = false;
  cmd->add_option("bvh", bvh, "BVH file")->required();
  cmd->add_option("more", more_bvh, "More dances of the same rig (variations) for a troupe: dancer i dances file i, in turn");
  cmd->add_option("--dancers", dancers, "A troupe of this many dancers in formation, each on its own variation (or its own place in the dance, a few bars on, mirrored every other one)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_flag("--unison", unison, "With --dancers: all dance the first dance together");
  cmd->add_option("--audio", audio, "Play this song with the dance; its clock drives the picture");
  cmd->add_option("--screenshot", screenshot, "Render one frame to this PNG and exit (no screen needed, a display server is)");
  cmd->add_option("--at", at, "With --screenshot: the time in seconds")->capture_default_str();
  cmd->add_option("--frames", frames_dir, "Render every frame to DIR/frame_000000.png ... and exit");
  cmd->add_option("--fps", fps, "With --frames: frames per second")->check(CLI::Range(1.0, 240.0))->capture_default_str();
  cmd->add_option("--duration", duration, "With --frames: seconds to render (default: the whole dance); playing: quit after this many seconds of the clock");
  cmd->add_option("--motion-fps", motion_fps, "The BVH's true frame rate, if its header is wrong")->check(CLI::PositiveNumber);
  cmd->add_flag("--fullscreen", fullscreen, "Full screen");
  cmd->add_option("--monitor", monitor, "With --fullscreen: monitor index");
  cmd->add_option("--width", width, "Image width")->check(CLI::Range(64, 7680))->capture_default_str();
  cmd->add_option("--height", height, "Image height")->check(CLI::Range(64, 4320))->capture_default_str();
  cmd->add_flag("--no-hud", no_hud, "Hide the HUD (h toggles it; hidden by default on the stage and in full screen)");
  static std::string background = "default";
  static bool no_floor = false;
  cmd->add_option("--background", background, "default, transparent (PNG with alpha for --frames and --screenshot, no floor), black, white, green, blue or #rrggbb")
      ->capture_default_str();
  cmd->add_flag("--no-floor", no_floor, "Draw no floor");
  static std::string avatar = "default", track;
  cmd->add_option("--avatar", avatar, "The character: default (the project's mannequin), sticks (the bones), or a .vrm / .glb / .gltf avatar")
      ->capture_default_str();
  cmd->add_option("--track", track, "With --frames: write each frame's screen position of every humanoid joint to this CSV (for attaching effects in a compositor)");
  static std::string look = "stage", camera = "show";
  cmd->add_option("--look", look, "stage (a pool of light on a dark floor, key and rim light, contact shadows, no HUD until h) or studio (grid floor, one light, the HUD)")
      ->capture_default_str();
  cmd->add_option("--camera", camera, "On the stage: show (with --audio the camera drifts with the music and changes shot at each phrase, the light pulses on the beats) or fixed")
      ->check(CLI::IsMember({"show", "fixed"}))
      ->capture_default_str();
  cmd->callback([] {
    MotionClip clip = read_bvh_file(bvh);
    if (motion_fps > 0) clip.frame_time = 1.0 / motion_fps;
    std::vector<MotionClip> more;
    for (const std::string& f : more_bvh) {
      more.push_back(read_bvh_file(f));
      if (motion_fps > 0) more.back().frame_time = 1.0 / motion_fps;
      const Skeleton& a = clip.skeleton;
      const Skeleton& b = more.back().skeleton;
      bool same = a.joints.size() == b.joints.size();
      for (size_t j = 0; same && j < a.joints.size(); ++j) same = a.joints[j].name == b.joints[j].name && a.joints[j].parent == b.joints[j].parent;
      if (!same) throw InputError(f + ": not the rig of " + bvh + " (a troupe's dances share one skeleton)");
    }
    const bool headless = !screenshot.empty() || !frames_dir.empty();
    if (!audio.empty() && headless) AudioFileReader check(audio, 22050.0);  // a song that does not open is an error even without sound
    viewer::WindowOptions wo;
    wo.visible = !headless;
    wo.fullscreen = fullscreen;
    wo.monitor = monitor;
    wo.width = width, wo.height = height;
    wo.look = parse_look(look);
    wo.background = parse_background(background, wo.look);
    wo.floor = !no_floor;
    wo.hud = !no_hud && !fullscreen && wo.background[3] >= 1.0f && wo.look == viewer::Look::Studio;
    wo.show = camera == "show";
    wo.dancers = dancers, wo.unison = unison;
    for (const MotionClip& m : more) wo.more_clips.push_back(&m);
    if (!audio.empty() && ((wo.look == viewer::Look::Stage && wo.show) || dancers > 1)) {
      const MusicAnalysis song = analyze_music(audio);
      if (wo.look == viewer::Look::Stage && wo.show) wo.cues = song_cues(song);
      if (song.tempo_bpm > 0) wo.canon_s = 8 * 60.0 / song.tempo_bpm;  // two bars of four
    }
    wo.title = std::filesystem::path(bvh).filename().string();
    wo.character = viewer::load_avatar(avatar);
    if (!screenshot.empty()) {
      viewer::save_screenshot(clip, at, screenshot, wo);
      std::fprintf(stderr, "d2m view: %s at %.2f s -> %s (%dx%d)\n", bvh.c_str(), at, screenshot.c_str(), wo.width, wo.height);
      return;
    }
    if (frames_dir.empty()) {
      const viewer::PlaybackReport r = viewer::play(clip, audio, wo, duration);
      std::fprintf(stderr, "d2m view: played %.2f s of %s on %s\n", r.played_s, bvh.c_str(), r.clock.c_str());
      return;
    }
    viewer::ViewerWindow win(clip.skeleton, wo);
    win.fit_floor(clip);
    std::vector<const MotionClip*> clips{&clip};
    clips.insert(clips.end(), wo.more_clips.begin(), wo.more_clips.end());
    viewer::TroupeSampler troupe(clips, wo.dancers, wo.unison, wo.canon_s);
    std::vector<Pose> poses;
    std::vector<bool> mirror;
    viewer::HudInfo hud;
    hud.title = std::filesystem::path(bvh).filename().string();
    if (!frames_dir.empty()) {
      std::filesystem::create_directories(frames_dir);
      const double len = duration > 0 ? std::min(duration, clip.duration_s()) : clip.duration_s();
      const int n = static_cast<int>(std::floor(len * fps + 1e-3));
      std::string csv = "frame,t,joint,x,y\n";
      for (int i = 0; i < n; ++i) {
        const double t = i / fps;
        troupe.poses_at(t, poses, mirror);
        hud.time_s = t;
        win.frame(poses, mirror, hud, i ? 1.0 / fps : 0.0);
        char name[64];
        std::snprintf(name, sizeof name, "frame_%06d.png", i);
        win.save_png((std::filesystem::path(frames_dir) / name).string());
        if (!track.empty()) csv += track_rows(win, i, t);
      }
      if (!track.empty()) write_file_atomically(track, [&](std::ostream& o) { o << csv; });
      std::fprintf(stderr, "d2m view: %d frames at %.0f fps in %s; make a video with:\n  ffmpeg -framerate %.0f -i %s/frame_%%06d.png -pix_fmt yuv420p dance.mp4\n",
                   n, fps, frames_dir.c_str(), fps, frames_dir.c_str());
      return;
    }
  });
}

}  // namespace d2m::cli
