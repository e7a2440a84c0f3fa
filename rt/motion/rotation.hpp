#pragma once
// Conversions between BVH Euler channels and quaternions, and the rotation angle between two
// orientations. Angular speed in d2m is always measured from quaternion differences: Euler deltas
// explode near gimbal lock (the salsa root sits at Y = ±90°).
#include <Eigen/Geometry>
#include <array>
#include <span>

#include "skeleton.hpp"

namespace d2m {

// Rotation of `axes` (0=X,1=Y,2=Z, in channel order) by `degrees`: R = R_a0 * R_a1 * ... .
Eigen::Quaterniond euler_to_quat(std::span<const int> axes, std::span<const double> degrees);

// Inverse of euler_to_quat for 1 to 3 rotation axes. `previous` (same length) picks, among the
// equivalent angle triples, the one nearest to it so that written curves stay continuous.
void quat_to_euler(const Eigen::Quaterniond& q, std::span<const int> axes, std::span<const double> previous,
                   std::span<double> degrees_out);

// The angle in radians of the rotation taking a to b (0..pi), robust for nearly equal inputs.
double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// Keeps q in the hemisphere of ref, so that interpolation takes the short way.
Eigen::Quaterniond align_hemisphere(const Eigen::Quaterniond& q, const Eigen::Quaterniond& ref);

// Yaw of a rotation about the vertical (Y) axis, in radians: the heading used to align features
// and to carry the dancer's facing across seams.
double heading_of(const Eigen::Quaterniond& root_rotation);

}  // namespace d2m
