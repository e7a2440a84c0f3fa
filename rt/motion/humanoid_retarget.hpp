#pragma once
// Any rig onto the canonical humanoid (rt/motion/humanoid), for the outputs that drive avatars.
//
// Bones are found by name and structure (rt/motion/humanoid_map). At construction the source rig is
// posed in the canonical T-pose: from its rest pose, each mapped joint in turn is swung so that its
// bone points the way the T-pose says, and the hips and the upper chest are turned so that hip-to-hip
// and shoulder-to-shoulder lie along +X (this fixes their twist). Any rest works: CMU's T-pose, the
// Bandai rig whose bones all rest along +X, the Character Creator rig along +Y.
//
// Per frame, a bone's canonical world rotation is the source joint's world rotation relative to its
// T-pose one (so its twist follows the capture), swung so that it points exactly at the next mapped
// joint down its chain (helper and twist joints in between are folded in); local rotations are taken
// against the nearest present canonical parent. A T-pose frame gives identity everywhere.
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "humanoid.hpp"
#include "pose.hpp"

namespace d2m {

// The world rotation turning the frame (left, up) onto (+X, +Y); identity when they are degenerate. A rest
// pose is faced forward by it, from its hips' or shoulders' left and its spine's up (the viewer's avatars
// too).
Eigen::Quaterniond align_frame(const Eigen::Vector3d& left, const Eigen::Vector3d& up);

struct HumanoidPose {
  std::array<Eigen::Quaterniond, kHumanBones> local;  // identity for a missing bone
  Eigen::Vector3d hips = Eigen::Vector3d::Zero();   // metres, scaled to the humanoid's hip height, floor at y = 0
};

class HumanoidRetarget {
 public:
  // `hip_height`: metres from the floor to the target humanoid's hips in its T-pose; 0 keeps the
  // source's own size (in metres: a rig taller than 5 units is taken to be in cm).
  explicit HumanoidRetarget(const Skeleton& source, double hip_height = 0.93);

  bool has(int bone) const { return joint_[static_cast<size_t>(bone)] >= 0; }
  int source_joint(int bone) const { return joint_[static_cast<size_t>(bone)]; }
  // The nearest present canonical ancestor, -1 for Hips.
  int present_parent(int bone) const { return present_parent_[static_cast<size_t>(bone)]; }
  // The source rig in the canonical T-pose (local rotations; translations as at rest).
  const Pose& source_tpose() const { return tpose_; }
  double scale() const { return scale_; }  // source units to the target's metres
  double hip_height() const { return hip_height_; }  // metres (the source's own with hip_height 0)
  // The VRM-required bones the source lacks, by name ("" when it has them all).
  std::string missing_required() const;
  // The canonical humanoid (joint i is HumanBone i, as reference_humanoid) with the source's own
  // proportions at the target's size: each present bone as long as the source's, a missing one of
  // length zero. What the retargeted rotations rebuild exactly, feet on the floor included.
  Skeleton humanoid_rig() const;

  // From the source's world joint positions and rotations (forward_kinematics). Allocates nothing.
  void retarget(const std::vector<Eigen::Vector3d>& positions, const std::vector<Eigen::Quaterniond>& rotations,
                HumanoidPose& out) const;

 private:
  int chain_target(int bone) const;  // the source joint the bone points at, -1 for none

  std::array<int, kHumanBones> joint_{};
  std::array<int, kHumanBones> present_parent_{};
  std::array<Eigen::Quaterniond, kHumanBones> tpose_world_inv_;
  Pose tpose_;
  std::array<Eigen::Vector3d, kHumanBones> tpose_pos_;  // world, source units
  std::array<double, kHumanBones> leaf_length_{};       // source units; 0 where a chain's end has nothing to go by
  double scale_ = 1.0, hip_height_ = 0.93;
};

}  // namespace d2m
