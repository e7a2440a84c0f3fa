#pragma once
// Legs, planted feet and two-bone IK, shared by the offline foot lock (offline/dance/foot_lock) and the live one
// (rt/motion/foot_planter): legs are found by their Unity humanoid names (rt/motion/humanoid_map), a foot is planted
// where its ankle stays near its lowest point without stepping, and an ankle is moved by rotating the hip
// and the knee only.
#include <utility>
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

struct ContactTest {
  double max_height;      // above the ankle's lowest point, in skeleton sizes
  double max_vertical;    // vertical speed, sizes per second
  double max_horizontal;  // horizontal speed beyond which the foot is stepping, not planted
  double min_contact_s;   // shorter contacts do not count
};

// The intervals [first, last] of frames where an ankle (its world positions at `fps`) is planted.
std::vector<std::pair<size_t, size_t>> planted_intervals(const std::vector<Eigen::Vector3d>& ankle, double fps, double size,
                                                         const ContactTest& test);

// Moves the ankle of `leg` to `target` by rotating the hip and the knee, keeping the knee in the plane it
// bends in now and the foot's world orientation (a target out of reach is approached as far as the leg
// goes; bones never stretch). `g` and `r` are the pose's global positions and rotations before the move.
void two_bone_ik(const Skeleton& s, const Leg& leg, const Eigen::Vector3d& target, const std::vector<Eigen::Vector3d>& g,
                 const std::vector<Eigen::Quaterniond>& r, Pose& pose);

}  // namespace d2m
