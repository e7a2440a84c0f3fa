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

#include <functional>

#include "camera.hpp"
#include "renderer.hpp"
#include "stage_director.hpp"
#include "rt/motion/motion_clip.hpp"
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
  // The character to draw (load_avatar); null, or a skeleton that does not map onto the humanoid:
  // the bones.
  std::shared_ptr<const CharacterModel> character;
  // The stage show (--look stage, unless --camera fixed): what the music says at a time (HudInfo's
  // time_s). Empty: nothing heard, the camera holds its first shot and the light is steady.
  bool show = true;
  std::function<StageCues(double t)> cues;
  // A troupe (viewer/troupe): how many dance, the other variations, in unison or not, the canon's step.
  int dancers = 1;
  bool unison = false;
  double canon_s = 4.0;
  std::vector<const MotionClip*> more_clips;
};

// --avatar: "default" (the project's mannequin; the bones if its file is missing), "sticks" (the
// bones), or a .glb / .gltf / .vrm file (InputError with the reason if it is not a usable avatar).
std::shared_ptr<const CharacterModel> load_avatar(const std::string& avatar);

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
  // A troupe (Renderer::set_poses): the camera follows its middle and stands back to take it all in.
  InputState frame(const std::vector<Pose>& poses, const std::vector<bool>& mirror, const HudInfo& hud, double dt);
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
  void fit_floor(const MotionClip& clip) { renderer_->fit_floor(clip); }
  const Renderer& renderer() const { return *renderer_; }

 private:
  void toggle_fullscreen();
  InputState draw_frame(const HudInfo& hud, double dt);
  GLFWwindow* win_ = nullptr;
  WindowOptions opt_;
  int w_ = 0, h_ = 0;
  unsigned fbo_ = 0, color_ = 0, depth_ = 0;
  std::unique_ptr<Renderer> renderer_;
  OrbitCamera camera_;
  StageDirector director_;
  InputState input_;
  std::function<void(char)> key_listener_;
  bool hud_on_ = true, full_ = false;
  int saved_x_ = 0, saved_y_ = 0, saved_w_ = 0, saved_h_ = 0;
  double last_x_ = 0, last_y_ = 0;
  bool dragging_ = false;
  friend struct WindowCallbacks;
};

}  // namespace d2m::viewer
