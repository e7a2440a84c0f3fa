#include "foot_lock.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "rt/motion/leg_ik.hpp"
#include "rt/motion/pose.hpp"
#include "rt/dsp/smoothing.hpp"

namespace d2m {

FootLockReport lock_feet(MotionClip& m, const FootLockOptions& o) {
  FootLockReport rep;
  const Skeleton& s = m.skeleton;
  if (m.frames < 3) return rep;
  const std::vector<Leg> legs = find_legs(s);
  rep.legs = static_cast<int>(legs.size());
  if (legs.empty()) return rep;
  const double size = std::max(1e-9, s.rest_height()), fps = m.fps();
  const auto nf = static_cast<size_t>(m.frames);
  std::vector<Pose> poses(nf);
  std::vector<std::vector<Eigen::Vector3d>> g(nf);
  std::vector<std::vector<Eigen::Quaterniond>> r(nf);
  for (size_t f = 0; f < nf; ++f) {
    channels_to_pose(s, m.frame(static_cast<int>(f)), poses[f]);
    forward_kinematics(s, poses[f], g[f], r[f]);
  }
  // Per leg: contact frames, grouped into intervals, each pinned at its mean floor position.
  std::vector<std::vector<double>> weight(legs.size(), std::vector<double>(nf, 0.0));
  std::vector<std::vector<Eigen::Vector3d>> target(legs.size(), std::vector<Eigen::Vector3d>(nf, Eigen::Vector3d::Zero()));
  double corr_sum = 0;
  long corr_n = 0;
  for (size_t l = 0; l < legs.size(); ++l) {
    const auto an = static_cast<size_t>(legs[l].ankle);
    std::vector<Eigen::Vector3d> ankle(nf);
    for (size_t f = 0; f < nf; ++f) ankle[f] = g[f][an];
    const int fade = std::max(1, static_cast<int>(std::lround(o.fade_s * fps)));
    for (const auto& [a, b] : planted_intervals(ankle, fps, size, {o.max_height, o.max_vertical, o.max_horizontal, o.min_contact_s})) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (size_t f = a; f <= b; ++f) mean += g[f][an];
      mean /= static_cast<double>(b - a + 1);
      ++rep.contacts;
      const long lo = static_cast<long>(a) - fade, hi = static_cast<long>(b) + fade;
      for (long f = std::max(0L, lo); f <= std::min(static_cast<long>(nf) - 1, hi); ++f) {
        const double w = f < static_cast<long>(a) ? smoothstep(static_cast<double>(f - lo) / fade)
                         : f > static_cast<long>(b) ? smoothstep(static_cast<double>(hi - f) / fade) : 1.0;
        if (w > weight[l][static_cast<size_t>(f)]) weight[l][static_cast<size_t>(f)] = w, target[l][static_cast<size_t>(f)] = mean;
      }
    }
    for (size_t f = 0; f < nf; ++f) {
      const double w = weight[l][f];
      if (w <= 0) continue;
      const Eigen::Vector3d cur = g[f][an];
      const Eigen::Vector3d want(cur.x() + w * (target[l][f].x() - cur.x()), cur.y(), cur.z() + w * (target[l][f].z() - cur.z()));
      corr_sum += std::hypot(want.x() - cur.x(), want.z() - cur.z()) / size, ++corr_n;
      two_bone_ik(s, legs[l], want, g[f], r[f], poses[f]);
      forward_kinematics(s, poses[f], g[f], r[f]);  // the other leg sees this leg's result (same hips)
    }
  }
  rep.mean_correction = corr_n ? corr_sum / static_cast<double>(corr_n) : 0.0;
  std::vector<double> prev(static_cast<size_t>(s.channel_count));
  for (size_t f = 0; f < nf; ++f) {
    if (f) std::copy(m.frame(static_cast<int>(f - 1)), m.frame(static_cast<int>(f - 1)) + s.channel_count, prev.begin());
    pose_to_channels(s, poses[f], f ? prev.data() : nullptr, m.frame(static_cast<int>(f)));
  }
  return rep;
}

}  // namespace d2m
