#pragma once
// A pose is what the engine samples, blends and streams: per joint a local translation and a
// local rotation. Channel values (BVH Euler degrees) are converted at the edges only.
#include <Eigen/Geometry>
#include <vector>

#include "skeleton.hpp"

namespace d2m {

struct Pose {
  std::vector<Eigen::Vector3d> translation;  // local; the rest offset unless the joint has position channels
  std::vector<Eigen::Quaterniond> rotation;  // local

  void resize(size_t joints) {
    translation.assign(joints, Eigen::Vector3d::Zero());
    rotation.assign(joints, Eigen::Quaterniond::Identity());
  }
};

// Position channels give the joint's local translation outright (they replace OFFSET, as the
// Bandai and CMU files expect: their position channels repeat the offset on non-root joints).
void channels_to_pose(const Skeleton& s, const double* values, Pose& out);

// Writes channel values for `pose`; `previous` (may be null) keeps Euler angles continuous.
void pose_to_channels(const Skeleton& s, const Pose& pose, const double* previous, double* out);

// Global joint positions and rotations.
void forward_kinematics(const Skeleton& s, const Pose& pose, std::vector<Eigen::Vector3d>& positions,
                        std::vector<Eigen::Quaterniond>& rotations);

}  // namespace d2m
