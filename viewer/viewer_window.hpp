#pragma once
#include <functional>
// The viewer's window (GLFW, OpenGL 3.3 core): draws into an offscreen framebuffer, so that a hidden
// window (headless screenshots and frame dumps under Xvfb) renders exactly like a visible one, then
// shows it. Keys: space pause, f full screen, h HUD, c camera preset, left/right seek, q or Esc quit.
// Mouse: drag to orbit, wheel to zoom.
#include <memory>
#include <array>
#include <string>
#include <vector>

#include "camera.hpp"
#include "renderer.hpp"
#include "rt/motion/pose.hpp"
#include "rt/motion/skeleton.hpp"

struct GLFWwindow;

namespace d2m::viewer {

struct WindowOptions {
  int width = 1280, height = 720;
  bool visible = true;
  bool fullscreen = false;
  int monitor = 0;
  bool hud = true;
  std::string title = "d2m";
  // RGBA clear colour; alpha 0 is a transparent background: no floor is drawn, the contact shadow is
  // kept as partial alpha, and screenshots and frames are written as PNG with alpha, for keying the
  // dancer over other video.
  std::array<float, 4> background{0.09f, 0.10f, 0.13f, 1.0f};
  bool floor = true;
  Look look = Look::Studio;
};

struct InputState {
  bool quit = false;    // q or Esc: the user wants to stop
  bool closed = false;  // the window was closed (a live engine runs on without it)
  bool paused = false;
  double seek_s = 0;  // requested seek since the last frame (left/right arrows: -5 / +5 s)
};

class ViewerWindow {
 public:
  // Throws InputError when there is no display (or no OpenGL 3.3).
  ViewerWindow(const Skeleton& skeleton, const WindowOptions& options);
  ~ViewerWindow();
  ViewerWindow(const ViewerWindow&) = delete;
  ViewerWindow& operator=(const ViewerWindow&) = delete;

  // Draws `pose` (camera following it; `dt` seconds since the last frame, 0 to jump) and, if the
  // window is visible, shows it. Returns the input since the last call.
  InputState frame(const Pose& pose, const HudInfo& hud, double dt);
  bool closed() const;
  // Keys the window does not use itself (t, d, [ and ], as characters), to the caller as they are
  // pressed, on the thread that calls frame(): `d2m live` taps the beat with them.
  void set_key_listener(std::function<void(char)> l) { key_listener_ = std::move(l); }
  // The last frame drawn, as a PNG (atomic write).
  void save_png(const std::string& path) const;
  // RGB pixels of the last frame, top row first.
  int channels() const { return opt_.background[3] < 1.0f ? 4 : 3; }  // of pixels(): RGBA over a transparent background
  std::vector<unsigned char> pixels() const;
  int width() const { return w_; }
  int height() const { return h_; }
  OrbitCamera& camera() { return camera_; }
  void set_floor(double y) { renderer_->set_floor(y); }

 private:
  void toggle_fullscreen();
  GLFWwindow* win_ = nullptr;
  WindowOptions opt_;
  int w_ = 0, h_ = 0;
  unsigned fbo_ = 0, color_ = 0, depth_ = 0;
  std::unique_ptr<Renderer> renderer_;
  OrbitCamera camera_;
  InputState input_;
  std::function<void(char)> key_listener_;
  bool hud_on_ = true, full_ = false;
  int saved_x_ = 0, saved_y_ = 0, saved_w_ = 0, saved_h_ = 0;
  double last_x_ = 0, last_y_ = 0;
  bool dragging_ = false;
  friend struct WindowCallbacks;
};

}  // namespace d2m::viewer
