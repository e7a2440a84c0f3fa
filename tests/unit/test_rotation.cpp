// Euler channels and quaternions, and angular speed that stays right near gimbal lock.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "offline/motion/motion_analysis.hpp"
#include "rt/motion/rotation.hpp"

namespace d2m {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Rotation, EulerRoundTripInEveryOrder) {
  const std::array<std::array<int, 3>, 6> orders = {{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-170, 170);
  for (const auto& o : orders) {
    for (int i = 0; i < 200; ++i) {
      const double deg[3] = {u(rng), u(rng) * 0.5, u(rng)};
      const Eigen::Quaterniond q = euler_to_quat(o, deg);
      double back[3];
      quat_to_euler(q, o, deg, back);  // previous = the true angles picks the same triple
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(back[k], deg[k], 1e-6);
      const double zero[3] = {0, 0, 0};
      quat_to_euler(q, o, zero, back);  // any previous: the same rotation
      EXPECT_LT(rotation_angle(euler_to_quat(o, back), q), 1e-9);
    }
  }
}

TEST(Rotation, ContinuityAcrossTheWrap) {
  const int axes[3] = {2, 1, 0};
  const double a[3] = {179.0, 10.0, 5.0};
  const double b[3] = {-179.0, 10.0, 5.0};  // 2 degrees further on
  double out[3];
  quat_to_euler(euler_to_quat(axes, b), axes, a, out);
  EXPECT_NEAR(out[0], 181.0, 1e-6);
  EXPECT_NEAR(rotation_angle(euler_to_quat(axes, a), euler_to_quat(axes, b)), 2.0 * kPi / 180.0, 1e-9);
}

// The salsa root sits at Y = +-90 degrees in Z-Y-X order. There a small real rotation shows up as
// huge opposite swings of Z and X; the quaternion difference measures the real, small speed.
TEST(Rotation, AngularSpeedNearGimbalLockComesFromQuaternions) {
  MotionClip clip;
  Joint root;
  root.name = "hip";
  root.channels = {Channel::Zrotation, Channel::Yrotation, Channel::Xrotation};
  clip.skeleton.joints = {root};
  clip.skeleton.index_channels();
  clip.frame_time = 1.0 / 60.0;
  const int axes[3] = {2, 1, 0};
  clip.frames = 3;
  std::vector<double> prev = {0, 89.99, 0};
  for (int f = 0; f < 3; ++f) {
    // A steady 1 degree per frame turn about world X at Y ~ 90: Euler Z and X swing wildly.
    Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(f * kPi / 180.0, Eigen::Vector3d::UnitX())) *
                           euler_to_quat(axes, std::array<double, 3>{0, 89.99, 0});
    double deg[3];
    quat_to_euler(q, axes, prev, deg);
    prev.assign(deg, deg + 3);
    clip.values.insert(clip.values.end(), deg, deg + 3);
  }
  const double euler_delta = std::abs(clip.values[3] - clip.values[0]) + std::abs(clip.values[5] - clip.values[2]);
  EXPECT_GT(euler_delta, 20.0);  // what an Euler-delta speed would have seen, in degrees per frame
  const auto speeds = joint_angular_speeds(clip, 60.0);
  EXPECT_NEAR(speeds[1], 60.0 * kPi / 180.0, 1e-3);  // 1 degree per frame at 60 fps
}

}  // namespace
}  // namespace d2m
