// Foot locking: a dance whose planted feet slide (the whole body drifts sideways) gets its feet pinned by
// two-bone IK, without turning the feet or stretching the legs; a skeleton without legs is left alone.
#include <gtest/gtest.h>

#include "offline/dance/foot_lock.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/motion/pose.hpp"

namespace d2m {
namespace {

struct FootStats {
  double skating = 0;  // mean horizontal speed of the ankles while near the floor and not lifting, sizes/s
  long contact_frames = 0;
};

FootStats foot_stats(const MotionClip& m) {
  const Skeleton& s = m.skeleton;
  const int feet[2] = {s.find("LeftFoot"), s.find("RightFoot")};
  const double size = s.rest_height();
  std::vector<std::vector<Eigen::Vector3d>> g(static_cast<size_t>(m.frames));
  std::vector<Eigen::Quaterniond> r;
  for (int f = 0; f < m.frames; ++f) forward_kinematics(s, m.pose(f), g[static_cast<size_t>(f)], r);
  FootStats st;
  double sum = 0;
  for (int j : feet) {
    double low = 1e300;
    for (const auto& p : g) low = std::min(low, p[static_cast<size_t>(j)].y());
    for (size_t f = 1; f < g.size(); ++f) {
      const Eigen::Vector3d v = (g[f][static_cast<size_t>(j)] - g[f - 1][static_cast<size_t>(j)]) * m.fps() / size;
      if ((g[f][static_cast<size_t>(j)].y() - low) / size < 0.02 && std::abs(v.y()) < 0.2) sum += std::hypot(v.x(), v.z()), ++st.contact_frames;
    }
  }
  st.skating = st.contact_frames ? sum / static_cast<double>(st.contact_frames) : 0.0;
  return st;
}

MotionClip drifting_dance() {
  MotionClip m = builtin_clips().front().clip;
  m.frames = std::min(m.frames, static_cast<int>(3 * m.fps()));
  m.values.resize(static_cast<size_t>(m.frames) * static_cast<size_t>(m.skeleton.channel_count));
  // The root drifts sideways at 0.15 body sizes per second: every planted foot slides.
  const double v = 0.15 * m.skeleton.rest_height();
  const Joint& root = m.skeleton.joints[0];
  int xchan = -1;
  for (size_t c = 0; c < root.channels.size(); ++c)
    if (root.channels[c] == Channel::Xposition) xchan = root.first_channel + static_cast<int>(c);
  for (int f = 0; f < m.frames; ++f) m.frame(f)[xchan] += v * f / m.fps();
  return m;
}

TEST(FootLock, PinsSlidingFeetWithoutTurningFeetOrStretchingLegs) {
  MotionClip m = drifting_dance();
  const MotionClip before = m;
  const FootStats a = foot_stats(m);
  ASSERT_GT(a.contact_frames, 50);
  ASSERT_GT(a.skating, 0.1) << "the test motion does slide";
  const FootLockReport rep = lock_feet(m);
  EXPECT_EQ(rep.legs, 2);
  EXPECT_GE(rep.contacts, 2) << "at least one planted interval per foot";
  const FootStats b = foot_stats(m);
  EXPECT_LT(b.skating, 0.35 * a.skating) << a.skating << " -> " << b.skating;
  // Feet keep their world orientation; legs keep their bone lengths (IK rotates, never stretches).
  const Skeleton& s = m.skeleton;
  const int lf = s.find("LeftFoot"), ll = s.find("LeftLeg"), lu = s.find("LeftUpLeg");
  std::vector<Eigen::Vector3d> p0, p1;
  std::vector<Eigen::Quaterniond> r0, r1;
  double worst_turn = 0, worst_len = 0;
  for (int f = 0; f < m.frames; f += 7) {
    forward_kinematics(s, before.pose(f), p0, r0);
    forward_kinematics(s, m.pose(f), p1, r1);
    worst_turn = std::max(worst_turn, r0[static_cast<size_t>(lf)].angularDistance(r1[static_cast<size_t>(lf)]));
    const double l0 = (p0[static_cast<size_t>(ll)] - p0[static_cast<size_t>(lu)]).norm() + (p0[static_cast<size_t>(lf)] - p0[static_cast<size_t>(ll)]).norm();
    const double l1 = (p1[static_cast<size_t>(ll)] - p1[static_cast<size_t>(lu)]).norm() + (p1[static_cast<size_t>(lf)] - p1[static_cast<size_t>(ll)]).norm();
    worst_len = std::max(worst_len, std::abs(l1 - l0));
  }
  EXPECT_LT(worst_turn, 1e-3);
  EXPECT_LT(worst_len, 1e-6 * s.rest_height() + 1e-4);
}

TEST(FootLock, ASkeletonWithoutLegsIsLeftAlone) {
  MotionClip m;
  m.skeleton.joints.resize(2);
  m.skeleton.joints[0].name = "Base";
  m.skeleton.joints[0].channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation};
  m.skeleton.joints[1].name = "Tip";
  m.skeleton.joints[1].parent = 0;
  m.skeleton.joints[1].offset = {0, 10, 0};
  m.skeleton.joints[1].channels = {Channel::Zrotation};
  m.skeleton.index_channels();
  m.frames = 30;
  for (int f = 0; f < 30; ++f) m.values.insert(m.values.end(), {0.1 * f, 0, 0, 2.0 * f, 1.0 * f});
  const auto values = m.values;
  EXPECT_EQ(lock_feet(m).legs, 0);
  EXPECT_EQ(m.values, values);
}

}  // namespace
}  // namespace d2m
