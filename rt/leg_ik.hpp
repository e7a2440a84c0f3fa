#pragma once
// Legs and two-bone IK, shared by the offline foot lock (offline/foot_lock) and the live one
// (rt/foot_planter): legs are found by their Unity humanoid names (rt/humanoid_map), and an ankle is
// moved by rotating the hip and the knee only.
#include <vector>

#include "pose.hpp"
#include "skeleton.hpp"

namespace d2m {

struct Leg {
  int hip = -1, knee = -1, ankle = -1;
};

// The left and right legs whose upper leg, lower leg and foot form a parent chain; none for a skeleton
// without recognisable legs.
std::vector<Leg> find_legs(const Skeleton& skeleton);

// Moves the ankle of `leg` to `target` by rotating the hip and the knee, keeping the knee in the plane it
// bends in now and the foot's world orientation (a target out of reach is approached as far as the leg
// goes; bones never stretch). `g` and `r` are the pose's global positions and rotations before the move.
void two_bone_ik(const Skeleton& s, const Leg& leg, const Eigen::Vector3d& target, const std::vector<Eigen::Vector3d>& g,
                 const std::vector<Eigen::Quaterniond>& r, Pose& pose);

}  // namespace d2m
