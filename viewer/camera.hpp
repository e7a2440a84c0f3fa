#pragma once
// An orbit camera that keeps the dancer framed: it follows the root smoothly on the floor plane and
// stands back in proportion to the skeleton's size, so any BVH unit (cm or m) looks the same.
#include <Eigen/Geometry>

namespace d2m::viewer {

struct OrbitCamera {
  double yaw = 0.35, pitch = 0.18;  // radians; yaw 0 looks at the dancer's front (+Z toward the camera)
  double distance_scale = 2.2;      // in body heights
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  bool have_target = false;
  int preset = 0;

  // Follows `root` (x, z) at `height` above `floor_y`; `dt` seconds since the last call (0: jump).
  void follow(const Eigen::Vector3d& root, double floor_y, double body_height, double dt);
  void next_preset();
  Eigen::Matrix4f view(double body_height) const;
  Eigen::Vector3d eye(double body_height) const;
  static Eigen::Matrix4f perspective(double fovy_rad, double aspect, double near_z, double far_z);
};

}  // namespace d2m::viewer
