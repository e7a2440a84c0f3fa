#pragma once
// The alpha_i of the Weight Effort W(f) = sum_i alpha_i |theta_dot_i|: defaults by body part from the
// joint's name (works for CMU, Reallusion CC, Bandai, Mixamo-style names), and joints that carry no
// motion at all (uncaptured fingers, face, twist bones) drop out by measurement.
#include <vector>

#include "rt/motion/skeleton.hpp"

namespace d2m {

// Weight for one joint name: 0 for fingers, face, toes' children, twist and helper bones; 0.5 for
// extremities and the root; 1 for spine, limbs and anything not recognised.
double body_part_weight(const Skeleton& s, int joint);

// Default weights, then zero for joints whose RMS angular speed (rad/s) over the clip is below
// `dead_rad_s`. `speeds` is frames x joints.
std::vector<double> joint_weights(const Skeleton& s, const std::vector<float>& speeds, int frames,
                                  double dead_rad_s = 0.05);

}  // namespace d2m
