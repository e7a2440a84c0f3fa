#include "camera.hpp"

#include <algorithm>
#include <cmath>

namespace d2m::viewer {

void OrbitCamera::follow(const Eigen::Vector3d& root, double floor_y, double h, double dt) {
  const Eigen::Vector3d want(root.x(), floor_y + 0.5 * h, root.z());
  if (!have_target || dt <= 0) {
    target = want;
    have_target = true;
    return;
  }
  const double a = 1.0 - std::exp(-dt / 0.6);  // a 0.6 s lag: the camera glides, the dancer moves
  target += a * (want - target);
}

void OrbitCamera::next_preset() {
  static const double presets[][2] = {{0.35, 0.18}, {0.0, 0.08}, {1.5708, 0.1}, {2.6, 0.3}, {0.0, 1.2}};
  preset = (preset + 1) % 5;
  yaw = presets[preset][0];
  pitch = presets[preset][1];
}

Eigen::Vector3d OrbitCamera::eye(double h) const {
  const double d = distance_scale * h;
  return target + d * Eigen::Vector3d(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
}

Eigen::Matrix4f OrbitCamera::view(double h) const {
  const Eigen::Vector3d e = eye(h);
  const Eigen::Vector3d f = (target - e).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  if (std::abs(f.dot(up)) > 0.99) up = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.cast<float>().transpose();
  m.block<1, 3>(1, 0) = u.cast<float>().transpose();
  m.block<1, 3>(2, 0) = -f.cast<float>().transpose();
  m(0, 3) = static_cast<float>(-s.dot(e));
  m(1, 3) = static_cast<float>(-u.dot(e));
  m(2, 3) = static_cast<float>(f.dot(e));
  return m;
}

Eigen::Matrix4f OrbitCamera::perspective(double fovy, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(fovy / 2);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = static_cast<float>(t / aspect);
  m(1, 1) = static_cast<float>(t);
  m(2, 2) = static_cast<float>((f + n) / (n - f));
  m(2, 3) = static_cast<float>(2 * f * n / (n - f));
  m(3, 2) = -1.0f;
  return m;
}

}  // namespace d2m::viewer
