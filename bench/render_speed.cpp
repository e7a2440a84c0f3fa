// The native viewer's speed: frames per second drawing a dance at 1280x720 on the stage with the
// default character, for a troupe of 1 and of 5 (the floors: 60 and 30 fps on Mesa's llvmpipe), in a
// hidden window (each frame is finished before the next, as a shown one would be).
//   xvfb-run -a -s "-screen 0 1280x720x24" build/rel/bench/render_speed DANCE.bvh [SECONDS]
#include <chrono>
#include <cmath>
#include <thread>
#include <cstdio>
#include <fstream>
#include <string>

#include "offline/formats/bvh_reader.hpp"
#include "viewer/gl.hpp"
#include "viewer/troupe.hpp"
#include "viewer/viewer_window.hpp"

int main(int argc, char** argv) {
  using namespace d2m;
  if (argc < 2) {
    std::fprintf(stderr, "usage: render_speed DANCE.bvh [SECONDS]\n");
    return 2;
  }
  const double seconds = argc > 2 ? std::stod(argv[2]) : 5.0;
  try {
    const MotionClip clip = read_bvh_file(argv[1]);
    std::string cpu = "unknown CPU";
    std::ifstream info("/proc/cpuinfo");
    for (std::string line; std::getline(info, line);)
      if (line.rfind("model name", 0) == 0) {
        cpu = line.substr(line.find(':') + 2);
        break;
      }
    int failures = 0;
    for (int dancers : {1, 5}) {
      viewer::WindowOptions wo;
      wo.visible = false;
      wo.look = viewer::Look::Stage;
      wo.background = {0.012f, 0.012f, 0.018f, 1.0f};
      wo.hud = false;
      wo.character = viewer::load_avatar("default");
      wo.dancers = dancers;
      viewer::ViewerWindow win(clip.skeleton, wo);
      win.fit_floor(clip);
      viewer::TroupeSampler troupe({&clip}, dancers, false, 4.0);
      std::vector<Pose> poses;
      std::vector<bool> mirror;
      viewer::HudInfo hud;
      const auto t0 = std::chrono::steady_clock::now();
      int frames = 0;
      double elapsed = 0;
      while (elapsed < seconds) {
        const double t = std::fmod(frames / 60.0, clip.duration_s());
        troupe.poses_at(t, poses, mirror);
        hud.time_s = t;
        win.frame(poses, mirror, hud, 1 / 60.0);
        ++frames;
        elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      const double fps = frames / elapsed;
      const double floor = dancers == 1 ? 60 : 30;
      if (dancers == 1)
        std::printf("render_speed: %s, GL %s on %s (%u cores)\n", reinterpret_cast<const char*>(glGetString(GL_RENDERER)),
                    reinterpret_cast<const char*>(glGetString(GL_VERSION)), cpu.c_str(), std::thread::hardware_concurrency());
      std::printf("render_speed: %d dancer%s at %dx%d: %.1f fps (%d frames in %.1f s; floor %.0f) %s\n", dancers, dancers > 1 ? "s" : "", win.width(),
                  win.height(), fps, frames, elapsed, floor, fps >= floor ? "ok" : "BELOW");
      failures += fps < floor;
    }
    return failures ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_speed: %s\n", e.what());
    return 2;
  }
}
