#include "pose_feed.hpp"

#include <algorithm>

namespace d2m::viewer {

double PoseFeed::display_time() const { return b_.seq ? b_.t - 0.01 : 0.0; }

bool PoseFeed::pose_at(double t, Pose& out) {
  const std::uint64_t n = bus_.newest();
  if (n < 2) return false;
  if (n != b_.seq) {
    if (!bus_.read(n, b_)) return false;
  }
  // The pose just before t: step back from the newest.
  std::uint64_t k = n;
  PoseFrame& a = a_;
  bool have = false;
  for (int back = 1; back < 64 && k > 1; ++back) {
    --k;
    if (!bus_.read(k, a)) break;
    if (a.t <= t) {
      have = true;
      break;
    }
  }
  const PoseFrame* lo = have ? &a : &b_;
  PoseFrame hi_frame;
  const PoseFrame* hi = &b_;
  if (have && k + 1 < n && bus_.read(k + 1, hi_frame)) hi = &hi_frame;
  const size_t nj = bus_.joint_count();
  out.translation.resize(nj);
  out.rotation.resize(nj);
  const double u = hi->t > lo->t ? std::clamp((t - lo->t) / (hi->t - lo->t), 0.0, 1.0) : 1.0;
  for (size_t j = 0; j < nj; ++j) {
    const float* p = lo->joints.data() + j * 7;
    const float* q = hi->joints.data() + j * 7;
    const Eigen::Vector3d ta(p[0], p[1], p[2]), tb(q[0], q[1], q[2]);
    const Eigen::Quaterniond ra(p[3], p[4], p[5], p[6]), rb(q[3], q[4], q[5], q[6]);
    out.translation[j] = (1 - u) * ta + u * tb;
    out.rotation[j] = ra.slerp(u, rb);
  }
  return true;
}

}  // namespace d2m::viewer
