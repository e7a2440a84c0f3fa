#include "pose.hpp"

#include "rotation.hpp"

namespace d2m {
namespace {

// Gathers one joint's rotation axes in channel order; returns how many.
int rotation_axes(const Joint& j, int axes[3]) {
  int n = 0;
  for (auto c : j.channels)
    if (is_rotation(c) && n < 3) axes[n++] = channel_axis(c);
  return n;
}

}  // namespace

void channels_to_pose(const Skeleton& s, const double* values, Pose& out) {
  if (out.rotation.size() != s.joints.size()) out.resize(s.joints.size());
  for (size_t ji = 0; ji < s.joints.size(); ++ji) {
    const Joint& j = s.joints[ji];
    Eigen::Vector3d t = j.offset;
    int axes[3];
    double deg[3];
    int n = 0;
    bool has_pos = false;
    for (size_t c = 0; c < j.channels.size(); ++c) {
      const double v = values[j.first_channel + static_cast<int>(c)];
      const Channel ch = j.channels[c];
      if (is_rotation(ch)) {
        if (n < 3) axes[n] = channel_axis(ch), deg[n++] = v;
      } else {
        if (!has_pos) t = Eigen::Vector3d::Zero(), has_pos = true;
        t[channel_axis(ch)] = v;
      }
    }
    out.translation[ji] = t;
    out.rotation[ji] = euler_to_quat(std::span<const int>(axes, static_cast<size_t>(n)),
                                     std::span<const double>(deg, static_cast<size_t>(n)));
  }
}

void pose_to_channels(const Skeleton& s, const Pose& pose, const double* previous, double* out) {
  for (size_t ji = 0; ji < s.joints.size(); ++ji) {
    const Joint& j = s.joints[ji];
    int axes[3];
    const int n = rotation_axes(j, axes);
    double prev[3] = {0, 0, 0}, deg[3] = {0, 0, 0};
    int r = 0;
    for (size_t c = 0; c < j.channels.size(); ++c)
      if (is_rotation(j.channels[c]) && r < 3 && previous) prev[r++] = previous[j.first_channel + static_cast<int>(c)];
    quat_to_euler(pose.rotation[ji], std::span<const int>(axes, static_cast<size_t>(n)),
                  std::span<const double>(prev, static_cast<size_t>(n)), std::span<double>(deg, static_cast<size_t>(n)));
    r = 0;
    for (size_t c = 0; c < j.channels.size(); ++c) {
      const Channel ch = j.channels[c];
      double& v = out[j.first_channel + static_cast<int>(c)];
      v = is_rotation(ch) ? (r < 3 ? deg[r++] : 0.0) : pose.translation[ji][channel_axis(ch)];
    }
  }
}

void forward_kinematics(const Skeleton& s, const Pose& pose, std::vector<Eigen::Vector3d>& positions,
                        std::vector<Eigen::Quaterniond>& rotations) {
  const size_t n = s.joints.size();
  positions.resize(n);
  rotations.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int p = s.joints[i].parent;
    if (p < 0) {
      positions[i] = pose.translation[i];
      rotations[i] = pose.rotation[i];
    } else {
      const auto pi = static_cast<size_t>(p);
      positions[i] = positions[pi] + rotations[pi] * pose.translation[i];
      rotations[i] = rotations[pi] * pose.rotation[i];
    }
  }
}

}  // namespace d2m
