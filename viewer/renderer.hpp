#pragma once
// Draws one pose of any BVH skeleton with OpenGL 3.3 core: bones as shaded capsules, a head, a floor,
// soft shadows under the dancer, and an optional HUD. Needs a current GL context; renders into whatever
// framebuffer is bound.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <array>
#include <vector>

#include "camera.hpp"
#include "look.hpp"
#include "rt/motion/pose.hpp"
#include "rt/motion/skeleton.hpp"

namespace d2m::viewer {

struct HudInfo {
  std::string title;
  double time_s = 0;
  double bpm = 0;
  bool locked = false;
  double beat_flash = 0;     // 1 at a beat, fading to 0
  char segment = ' ';
  double lookahead_s = -1;   // < 0: not shown
  double latency_ms = -1;
  long long xruns = -1;
  bool input_shown = false;  // the live input's level (a hot input may be above 0 dBFS)
  double input_dbfs = 0;
  bool input_quiet = false;  // below the silence gate: the dancer waits
  std::string beat_source;   // live: the beat followed and whether the audio agrees; empty: not shown
  bool paused = false;
};

class Renderer {
 public:
  explicit Renderer(const Skeleton& skeleton);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // World positions of every joint (and end sites) for `pose`.
  void set_pose(const Pose& pose);
  const Eigen::Vector3d& root_position() const { return joints_[0]; }
  double body_height() const { return height_; }
  // The floor: the lowest point the dancer's feet reached, adopted quickly downward and slowly upward.
  double floor_y() const { return floor_y_; }
  // Fixes the floor (a clip's lowest point over its whole length) instead of tracking it.
  void set_floor(double y) { floor_y_ = y, have_floor_ = true, floor_fixed_ = true; }
  void set_look(Look look) { look_ = look; }
  void draw(int width, int height, const OrbitCamera& camera, const HudInfo* hud, const std::array<float, 4>& background, bool floor);

 private:
  struct Mesh {
    unsigned vao = 0, vbo = 0;
    int count = 0;
  };
  Mesh upload(const std::vector<float>& interleaved);
  void draw_mesh(const Mesh& m, const Eigen::Matrix4f& model, const Eigen::Matrix4f& vp, const Eigen::Vector4f& color);
  void draw_hud(int width, int height, const HudInfo& hud);
  void draw_floor(const Eigen::Matrix4f& vp, const OrbitCamera& camera, const std::array<float, 4>& background);
  void draw_shadows(const Eigen::Matrix4f& vp);
  void set_lights(const OrbitCamera& camera);

  Skeleton skeleton_;
  double height_ = 1.0;
  int head_ = -1;
  std::vector<Eigen::Vector3d> joints_, ends_;
  std::vector<Eigen::Quaterniond> rotations_;
  double floor_y_ = 0;
  bool have_floor_ = false, floor_fixed_ = false;
  Look look_ = Look::Studio;
  unsigned lit_ = 0, floor_ = 0, pool_ = 0, shadow_ = 0, flat_ = 0;
  Mesh cylinder_, sphere_, quad_;
  unsigned hud_vao_ = 0, hud_vbo_ = 0;
};

}  // namespace d2m::viewer
