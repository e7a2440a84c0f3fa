#include "humanoid_clip.hpp"

#include "humanoid_retarget.hpp"

namespace d2m {

MotionClip humanoid_clip(const MotionClip& source) {
  const HumanoidRetarget r(source.skeleton, 0.0);
  // The humanoid's present bones only, each on its nearest present canonical parent.
  const Skeleton rig = r.humanoid_rig();
  std::vector<int> bone_of, joint_of(kHumanBones, -1);
  MotionClip out;
  out.name = source.name;
  out.frame_time = source.frame_time;
  out.frames = source.frames;
  for (int b = 0; b < kHumanBones; ++b) {
    if (!r.has(b)) continue;
    Joint j = rig.joints[static_cast<size_t>(b)];
    j.parent = r.present_parent(b) < 0 ? -1 : joint_of[static_cast<size_t>(r.present_parent(b))];
    joint_of[static_cast<size_t>(b)] = static_cast<int>(out.skeleton.joints.size());
    bone_of.push_back(b);
    out.skeleton.joints.push_back(j);
  }
  // A bone that ends the present chain (a foot without toes) gets an end site along its rest direction.
  std::vector<bool> has_child(out.skeleton.joints.size(), false);
  for (const Joint& j : out.skeleton.joints)
    if (j.parent >= 0) has_child[static_cast<size_t>(j.parent)] = true;
  for (size_t j = 0; j < out.skeleton.joints.size(); ++j) {
    Joint& joint = out.skeleton.joints[j];
    if (!has_child[j] && (!joint.has_end_site || joint.end_site.isZero()))
      joint.has_end_site = true, joint.end_site = human_bone_rest_direction(bone_of[j]) * 0.05;
  }
  out.skeleton.index_channels();
  out.values.resize(static_cast<size_t>(out.frames) * static_cast<size_t>(out.skeleton.channel_count));
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  HumanoidPose h;
  Pose src, p;
  p.resize(out.skeleton.joints.size());
  for (size_t j = 0; j < out.skeleton.joints.size(); ++j) p.translation[j] = out.skeleton.joints[j].offset;
  for (int f = 0; f < source.frames; ++f) {
    channels_to_pose(source.skeleton, source.frame(f), src);
    forward_kinematics(source.skeleton, src, pos, rot);
    r.retarget(pos, rot, h);
    p.translation[0] = h.hips;
    for (size_t j = 0; j < bone_of.size(); ++j) p.rotation[j] = h.local[static_cast<size_t>(bone_of[j])];
    pose_to_channels(out.skeleton, p, f ? out.frame(f - 1) : nullptr, out.frame(f));
  }
  return out;
}

MotionClip humanoid_clip(const MotionClip& source, const Skeleton& rig) {
  const HumanoidRetarget r(source.skeleton, rig.joints.at(0).offset.y());
  MotionClip out;
  out.name = source.name;
  out.frame_time = source.frame_time;
  out.frames = source.frames;
  out.skeleton = rig;
  out.values.resize(static_cast<size_t>(out.frames) * static_cast<size_t>(out.skeleton.channel_count));
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  HumanoidPose h;
  Pose src, p;
  p.resize(rig.joints.size());
  for (size_t j = 0; j < rig.joints.size(); ++j) p.translation[j] = rig.joints[j].offset;
  for (int f = 0; f < source.frames; ++f) {
    channels_to_pose(source.skeleton, source.frame(f), src);
    forward_kinematics(source.skeleton, src, pos, rot);
    r.retarget(pos, rot, h);
    p.translation[0] = h.hips;
    for (int b = 0; b < kHumanBones; ++b) p.rotation[static_cast<size_t>(b)] = h.local[static_cast<size_t>(b)];
    pose_to_channels(out.skeleton, p, f ? out.frame(f - 1) : nullptr, out.frame(f));
  }
  return out;
}

}  // namespace d2m
