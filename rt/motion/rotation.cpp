#include "rotation.hpp"

#include <cmath>
#include <numbers>

namespace d2m {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d unit_axis(int a) { return Eigen::Vector3d::Unit(a); }

// Nearest representative of `angle` (degrees) modulo 360 to `ref`.
double unwrap_near(double angle, double ref) {
  return angle + 360.0 * std::round((ref - angle) / 360.0);
}

}  // namespace

Eigen::Quaterniond euler_to_quat(std::span<const int> axes, std::span<const double> degrees) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (size_t i = 0; i < axes.size(); ++i)
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(degrees[i] * kDeg, unit_axis(axes[i])));
  return q;
}

void quat_to_euler(const Eigen::Quaterniond& q, std::span<const int> axes, std::span<const double> previous,
                   std::span<double> out) {
  const size_t n = axes.size();
  if (n == 0) return;
  if (n == 1) {
    // Twist about the single axis (exact when q is a pure rotation about it).
    const double s = q.vec()[axes[0]];
    out[0] = unwrap_near(2.0 * std::atan2(s, q.w()) / kDeg, previous[0]);
    return;
  }
  // Three distinct axes (a Tait-Bryan order); two axes are solved as three with the missing one
  // appended and then dropped, which is exact whenever q has no component about it.
  int a0 = axes[0], a1 = axes[1], a2 = n == 3 ? axes[2] : 3 - axes[0] - axes[1];
  if (a0 == a1 || a1 == a2 || a0 == a2) {
    // Proper Euler orders (X Y X ...) are not written by BVH tools we know; fall back to Eigen.
    Eigen::Vector3d e = q.toRotationMatrix().eulerAngles(a0, a1, a2) / kDeg;
    for (size_t i = 0; i < n; ++i) out[i] = unwrap_near(e[static_cast<int>(i)], previous[i]);
    return;
  }
  Eigen::Vector3d e = q.normalized().toRotationMatrix().eulerAngles(a0, a1, a2) / kDeg;
  // The other triple giving the same rotation for distinct axes: (a+180, 180-b, c+180).
  Eigen::Vector3d alt(e[0] + 180.0, 180.0 - e[1], e[2] + 180.0);
  double prev3[3] = {previous[0], previous[1], n == 3 ? previous[2] : 0.0};
  auto cost = [&](Eigen::Vector3d& v) {
    double c = 0.0;
    for (int i = 0; i < 3; ++i) {
      v[i] = unwrap_near(v[i], prev3[i]);
      c += (v[i] - prev3[i]) * (v[i] - prev3[i]);
    }
    return c;
  };
  const double ce = cost(e), ca = cost(alt);
  const Eigen::Vector3d& best = ca < ce ? alt : e;
  for (size_t i = 0; i < n; ++i) out[i] = best[static_cast<int>(i)];
}

double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

Eigen::Quaterniond align_hemisphere(const Eigen::Quaterniond& q, const Eigen::Quaterniond& ref) {
  if (q.dot(ref) < 0.0) return Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z());
  return q;
}

double heading_of(const Eigen::Quaterniond& q) {
  // Rotate the forward axis and project it on the floor; fall back to the side axis when the forward
  // axis points straight up or down (the root pitched by 90 degrees).
  Eigen::Vector3d f = q * Eigen::Vector3d::UnitZ();
  if (f.x() * f.x() + f.z() * f.z() < 1e-6) {
    const Eigen::Vector3d s = q * Eigen::Vector3d::UnitX();
    return std::atan2(-s.z(), s.x());
  }
  return std::atan2(f.x(), f.z());
}

}  // namespace d2m
