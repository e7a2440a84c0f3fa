#pragma once
// Draws one pose of any BVH skeleton with OpenGL 3.3 core: a skinned character (skinned on the GPU)
// when one is given and the skeleton maps onto the canonical humanoid, else the bones as shaded
// capsules with a head; a floor, soft shadows under the dancer, and an optional HUD. Needs a current
// GL context; renders into whatever framebuffer is bound.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <array>
#include <vector>

#include <memory>

#include "camera.hpp"
#include "character.hpp"
#include "look.hpp"
#include "rt/motion/motion_clip.hpp"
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
  // `character` may be null (or not fit the skeleton: then the bones are drawn); it must outlive this.
  Renderer(const Skeleton& skeleton, const CharacterModel* character);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // World positions of every joint (and end sites) for `pose`.
  void set_pose(const Pose& pose);
  // A troupe (--dancers): pose i danced at formation place i (place 0, in front, is the lead, whose
  // pose set_pose and the accessors below hold); `mirror[i]`: danced mirrored left for right (a
  // variation any pose stream has). The character only; the bones draw the lead alone.
  void set_poses(const std::vector<Pose>& poses, const std::vector<bool>& mirror);
  // The troupe's middle on the floor plane and its width (0 for one dancer).
  Eigen::Vector3d troupe_centre() const;
  double troupe_extent() const;
  const Eigen::Vector3d& root_position() const { return character_ ? cpose_.bones[0] : joints_[0]; }
  bool drawing_character() const { return character_ != nullptr; }
  // The humanoid's bones of the drawn character, world positions (character only).
  const CharacterPose& character_pose() const { return cpose_; }
  const std::vector<Eigen::Vector3d>& joint_positions() const { return joints_; }
  const Skeleton& skeleton() const { return skeleton_; }
  // The floor for a whole clip: its lowest point as drawn (the character's soles, or the bones').
  void fit_floor(const MotionClip& clip);
  // Pixel coordinates (top-left origin) of a world point in the last frame drawn.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const;
  double body_height() const { return height_; }
  // The floor: the lowest point the dancer's feet reached, adopted quickly downward and slowly upward.
  double floor_y() const { return floor_y_; }
  // Fixes the floor (a clip's lowest point over its whole length) instead of tracking it.
  void set_floor(double y) { floor_y_ = y, have_floor_ = true, floor_fixed_ = true; }
  void set_look(Look look) { look_ = look; }
  void set_light_gain(double g) { light_gain_ = g; }  // the stage's key light, pulsing with the music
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
  void set_lights(unsigned program, const OrbitCamera& camera);
  void upload_character();
  void draw_character(const Eigen::Matrix4f& vp, int bone_base);
  void draw_character_shadows(const CharacterPose& pose);
  void draw_sticks(const Eigen::Matrix4f& vp);
  double lowest_point() const;

  Skeleton skeleton_;
  double height_ = 1.0;
  int head_ = -1;
  std::vector<Eigen::Vector3d> joints_, ends_;
  std::vector<Eigen::Quaterniond> rotations_;
  double floor_y_ = 0;
  bool have_floor_ = false, floor_fixed_ = false;
  Look look_ = Look::Studio;
  double light_gain_ = 1.0;
  Eigen::Matrix4f last_vp_ = Eigen::Matrix4f::Identity();
  int last_w_ = 1, last_h_ = 1;
  unsigned lit_ = 0, floor_ = 0, pool_ = 0, shadow_ = 0, flat_ = 0;
  Mesh cylinder_, sphere_, quad_;
  unsigned hud_vao_ = 0, hud_vbo_ = 0;
  // The character: its retargeting, its pose, and its buffers (vertices, indices, a texture buffer
  // of skinning matrices, and the base-colour images).
  // The troupe's other dancers as drawn (their place's offset applied), and whether to mirror the next pose.
  struct Figure {
    CharacterPose pose;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  };
  std::vector<Figure> troupe_;
  std::vector<Eigen::Matrix4f> skin_all_;  // every dancer's skinning matrices, uploaded once a frame
  bool mirror_ = false;
  const CharacterModel* character_ = nullptr;
  std::unique_ptr<HumanoidRetarget> retarget_;
  HumanoidPose hpose_;
  CharacterPose cpose_;
  unsigned skin_ = 0, char_vao_ = 0, char_vbo_ = 0, char_ibo_ = 0, bone_tbo_ = 0, bone_tex_ = 0;
  std::vector<unsigned> images_;
};

}  // namespace d2m::viewer
