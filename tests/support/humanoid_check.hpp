#pragma once
// A receiver's view of the canonical humanoid: the local rotations d2m sends, applied to the reference
// T-pose humanoid, give world bone directions that are compared with the source rig's own forward
// kinematics; and the feet of that rebuilt avatar against the source's, scaled to its size.
#include <algorithm>
#include <cmath>
#include <vector>

#include "rt/motion/humanoid_retarget.hpp"

namespace d2m::test {

struct HumanoidCheck {
  std::vector<double> angle_deg;  // per bone and frame: rebuilt direction against the source's
  double worst_foot_m = 0;        // |rebuilt - source| lowest foot height (metres), over frames with a foot on the floor
  int foot_frames = 0;
};

// The direction a source joint's chain goes on from `bone`: to the next mapped joint, or along its end
// site or its children (hands, head, toes). Zero when there is nothing to go by.
inline Eigen::Vector3d source_direction(const Skeleton& s, const HumanoidRetarget& r, int bone, const std::vector<Eigen::Vector3d>& pos,
                                        const std::vector<Eigen::Quaterniond>& rot) {
  const auto j = static_cast<size_t>(r.source_joint(bone));
  for (int b = human_bone_chain_next(bone); b >= 0; b = human_bone_chain_next(b))
    if (r.has(b)) return pos[static_cast<size_t>(r.source_joint(b))] - pos[j];
  Eigen::Vector3d local = s.joints[j].has_end_site ? s.joints[j].end_site : Eigen::Vector3d::Zero();
  for (size_t c = j + 1; c < s.joints.size() && !s.joints[j].has_end_site; ++c)
    if (s.joints[c].parent == static_cast<int>(j)) local += s.joints[c].offset;
  return rot[j] * local;
}

// `receiver`: the avatar the rotations are applied to, a humanoid whose joint i is HumanBone i.
inline HumanoidCheck check_humanoid(const Skeleton& s, const std::vector<Pose>& frames, const Skeleton& receiver, double hip_height = 0.93) {
  const HumanoidRetarget r(s, hip_height);
  const Skeleton& ref = receiver;
  HumanoidCheck out;
  std::vector<Eigen::Vector3d> pos, ref_pos;
  std::vector<Eigen::Quaterniond> rot, ref_rot;
  HumanoidPose h;
  Pose ref_pose;
  ref_pose.resize(ref.joints.size());
  for (size_t j = 0; j < ref.joints.size(); ++j) ref_pose.translation[j] = ref.joints[j].offset;
  auto lowest_foot = [&](const std::vector<Eigen::Vector3d>& p, auto joint_of) {
    double y = 1e9;
    for (HumanBone f : {HumanBone::LeftFoot, HumanBone::RightFoot, HumanBone::LeftToes, HumanBone::RightToes})
      if (r.has(index_of(f))) y = std::min(y, p[static_cast<size_t>(joint_of(index_of(f)))].y());
    return y;
  };
  std::vector<double> src_low, ref_low;
  for (const Pose& f : frames) {
    forward_kinematics(s, f, pos, rot);
    r.retarget(pos, rot, h);
    ref_pose.translation[0] = h.hips;
    for (int b = 0; b < kHumanBones; ++b) ref_pose.rotation[static_cast<size_t>(b)] = h.local[static_cast<size_t>(b)];
    forward_kinematics(ref, ref_pose, ref_pos, ref_rot);
    for (int b = 0; b < kHumanBones; ++b) {
      if (!r.has(b)) continue;
      const Eigen::Vector3d want = source_direction(s, r, b, pos, rot);
      if (want.norm() < 1e-9) continue;
      // The rebuilt bone's direction: towards the same next present bone, or along its rest direction.
      Eigen::Vector3d got = ref_rot[static_cast<size_t>(b)] * human_bone_rest_direction(b);
      for (int c = human_bone_chain_next(b); c >= 0; c = human_bone_chain_next(c))
        if (r.has(c)) {
          got = ref_pos[static_cast<size_t>(c)] - ref_pos[static_cast<size_t>(b)];
          break;
        }
      const double cosine = std::clamp(got.normalized().dot(want.normalized()), -1.0, 1.0);
      out.angle_deg.push_back(std::acos(cosine) * 180.0 / M_PI);
    }
    src_low.push_back(lowest_foot(pos, [&](int b) { return r.source_joint(b); }) * r.scale());
    ref_low.push_back(lowest_foot(ref_pos, [](int b) { return b; }));
  }
  // A source foot is on the floor when its lowest joint is within 2 cm (at the avatar's size) of where
  // it is in the clip's lowest 5 % of frames; the rebuilt avatar's foot should then be where the source's is.
  std::vector<double> sorted = src_low;
  std::sort(sorted.begin(), sorted.end());
  const double floor = sorted.empty() ? 0 : sorted[sorted.size() / 20];
  for (size_t i = 0; i < src_low.size(); ++i)
    if (std::abs(src_low[i] - floor) < 0.02) {
      ++out.foot_frames;
      out.worst_foot_m = std::max(out.worst_foot_m, std::abs(ref_low[i] - src_low[i]));
    }
  return out;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace d2m::test
