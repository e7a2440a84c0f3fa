#include "playback.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "clip_sampler.hpp"
#include "troupe.hpp"
#include "rt/audio/audio_player.hpp"
#include "rt/core/error.hpp"

namespace d2m::viewer {

void save_screenshot(const MotionClip& clip, double at, const std::string& png, WindowOptions wo) {
  wo.visible = false;
  ViewerWindow win(clip.skeleton, wo);
  win.fit_floor(clip);
  HudInfo hud;
  hud.title = wo.title;
  hud.time_s = at;
  std::vector<const MotionClip*> clips{&clip};
  clips.insert(clips.end(), wo.more_clips.begin(), wo.more_clips.end());
  TroupeSampler troupe(clips, wo.dancers, wo.unison, wo.canon_s);
  std::vector<Pose> poses;
  std::vector<bool> mirror;
  troupe.poses_at(at, poses, mirror);
  win.frame(poses, mirror, hud, 0);
  win.save_png(png);
}

PlaybackReport play(const MotionClip& clip, const std::string& audio, WindowOptions wo, double duration_s) {
  std::unique_ptr<AudioPlayer> player;
  if (!audio.empty()) {
    try {
      player = std::make_unique<AudioPlayer>(audio);
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (what.find("audio output") == std::string::npos && what.find("PortAudio") == std::string::npos) throw;
      std::fprintf(stderr, "d2m view: %s; playing without sound, on the wall clock\n", e.what());
    }
  }
  wo.visible = true;
  ViewerWindow win(clip.skeleton, wo);
  win.fit_floor(clip);
  std::vector<const MotionClip*> clips{&clip};
  clips.insert(clips.end(), wo.more_clips.begin(), wo.more_clips.end());
  TroupeSampler troupe(clips, wo.dancers, wo.unison, wo.canon_s);
  std::vector<Pose> poses;
  std::vector<bool> mirror;
  HudInfo hud;
  hud.title = wo.title;
  using Clock = std::chrono::steady_clock;
  auto wall0 = Clock::now();
  double wall_offset = 0, last = -1;
  bool paused = false;
  if (player) player->start();
  for (;;) {
    const double t = player ? player->time_s()
                            : paused ? wall_offset : wall_offset + std::chrono::duration<double>(Clock::now() - wall0).count();
    troupe.poses_at(t, poses, mirror);
    hud.time_s = t;
    hud.paused = paused;
    const InputState in = win.frame(poses, mirror, hud, last < 0 ? 0.0 : std::max(0.0, t - last));
    last = t;
    if (in.quit || in.closed || (duration_s > 0 && t >= duration_s)) break;
    if (in.paused != paused) {
      paused = in.paused;
      if (player) player->set_paused(paused);
      else if (paused) wall_offset = t;
      else wall0 = Clock::now();
    }
    if (in.seek_s != 0) {
      const double to = std::clamp(t + in.seek_s, 0.0, clip.duration_s());
      if (player) player->seek(to);
      else wall_offset = to, wall0 = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(4));
  }
  return {std::max(0.0, last), player ? "the audio output " + player->output() : "the wall clock"};
}

}  // namespace d2m::viewer
