#include "clip_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace d2m::viewer {

void ClipSampler::pose_at(double t, Pose& out) {
  if (clip_.frames <= 0) return;
  const double f = std::clamp(t / clip_.frame_time, 0.0, static_cast<double>(clip_.frames - 1));
  const int a = static_cast<int>(std::floor(f));
  const int b = std::min(clip_.frames - 1, a + 1);
  const double u = f - a;
  channels_to_pose(clip_.skeleton, clip_.frame(a), out);
  if (u < 1e-9 || a == b) return;
  channels_to_pose(clip_.skeleton, clip_.frame(b), b_);
  for (size_t j = 0; j < out.rotation.size(); ++j) {
    out.rotation[j] = out.rotation[j].slerp(u, b_.rotation[j]);
    out.translation[j] = (1 - u) * out.translation[j] + u * b_.translation[j];
  }
}

double ClipSampler::floor_y() const {
  double low = 1e300;
  Pose p;
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  const int step = std::max(1, clip_.frames / 400);
  for (int f = 0; f < clip_.frames; f += step) {
    channels_to_pose(clip_.skeleton, clip_.frame(f), p);
    forward_kinematics(clip_.skeleton, p, pos, rot);
    for (size_t j = 0; j < pos.size(); ++j) {
      low = std::min(low, pos[j].y());
      const Joint& jt = clip_.skeleton.joints[j];
      if (jt.has_end_site) low = std::min(low, (pos[j] + rot[j] * jt.end_site).y());
    }
  }
  return low < 1e299 ? low : 0.0;
}

}  // namespace d2m::viewer
