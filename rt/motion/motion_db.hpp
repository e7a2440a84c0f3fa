#pragma once
// The motion database: everything the runtime needs about a library of dance clips, precomputed
// offline (keyframes, intensity, connectability features and the transition table) so that rt/
// loads it in milliseconds without parsing BVH. One database holds one skeleton.
//
// File layout (little-endian): 8-byte magic "D2MMDB\r\n", u32 format version, u32 flags,
// u64 payload size, u32 CRC-32 of the payload, u32 zero, then the payload (see motion_db.cpp).
#include <cstdint>
#include <string>
#include <vector>

#include "pose.hpp"
#include "skeleton.hpp"

namespace d2m {

inline constexpr std::uint32_t kMotionDbVersion = 1;

struct DbClip {
  std::string name;
  std::string style;
  double fps = 60.0;  // the true capture rate (after any override)
  int frames = 0;
  std::vector<float> rotations;     // frames x joints x (w, x, y, z), local
  std::vector<float> translations;  // frames x translating joints x 3, local
  std::vector<float> effort;        // W(f), smoothed, rad/s
  std::vector<std::int32_t> keyframes;  // frame indices of stop poses, increasing
  std::vector<float> intensity;     // mean W between keyframe i and i+1
  // frames x feature joints x 6: position and velocity in the root's heading frame, in units of the
  // skeleton's height (and height per second), so thresholds do not depend on cm versus metres.
  std::vector<float> features;
};

// Playing clip `from_clip` up to keyframe `from_key`, then clip `to_clip` from keyframe `to_key`
// onwards, looks natural: pose and velocity at the seam both fall under the thresholds.
struct Transition {
  std::uint32_t from_clip, from_key, to_clip, to_key;
  float pose_cost, velocity_cost;
};

struct ConnectabilityThresholds {
  float max_pose = 0.10f;      // RMS joint position difference, in body heights
  float max_velocity = 0.60f;  // RMS joint velocity difference, in body heights per second
  std::uint32_t max_per_keyframe = 24;  // best transitions kept from each keyframe
};

struct MotionDatabase {
  Skeleton skeleton;
  double height = 1.0;  // rest-pose size used to normalise features
  std::vector<std::int32_t> translating_joints;  // joints with position channels
  std::vector<std::int32_t> feature_joints;
  std::vector<float> joint_weights;  // alpha_i of the Weight Effort, per joint
  ConnectabilityThresholds thresholds;
  std::vector<DbClip> clips;
  std::vector<Transition> transitions;

  size_t feature_stride() const { return feature_joints.size() * 6; }
  const float* features(int clip, int frame) const {
    return clips[static_cast<size_t>(clip)].features.data() + static_cast<size_t>(frame) * feature_stride();
  }
  void pose(int clip, int frame, Pose& out) const;
  // The pose at a fractional source time (seconds, clamped to the clip): slerp between the two frames.
  void pose_at(int clip, double src_s, Pose& out, Pose& scratch) const;
};

std::string serialize_motion_db(const MotionDatabase& db);
MotionDatabase deserialize_motion_db(std::string_view bytes, const std::string& what);
void save_motion_db(const std::string& path, const MotionDatabase& db);  // atomic
MotionDatabase load_motion_db(const std::string& path);

}  // namespace d2m
