#include "humanoid_retarget.hpp"

#include <algorithm>
#include <string>

#include "humanoid_map.hpp"

namespace d2m {
namespace {

constexpr int kHips = index_of(HumanBone::Hips);


Eigen::Quaterniond swing(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  if (from.norm() < 1e-12 || to.norm() < 1e-12) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond::FromTwoVectors(from, to);
}

}  // namespace

Eigen::Quaterniond align_frame(const Eigen::Vector3d& left, const Eigen::Vector3d& up) {
  if (up.norm() < 1e-9) return Eigen::Quaterniond::Identity();
  const Eigen::Vector3d y = up.normalized();
  Eigen::Vector3d x = left - left.dot(y) * y;
  if (x.norm() < 1e-9) return Eigen::Quaterniond::FromTwoVectors(y, Eigen::Vector3d::UnitY());
  x.normalize();
  Eigen::Matrix3d f;
  f.col(0) = x, f.col(1) = y, f.col(2) = x.cross(y);
  return Eigen::Quaterniond(Eigen::Matrix3d(f.transpose())).normalized();
}

int HumanoidRetarget::chain_target(int bone) const {
  for (int b = human_bone_chain_next(bone); b >= 0; b = human_bone_chain_next(b))
    if (has(b)) return joint_[static_cast<size_t>(b)];
  return -1;
}

HumanoidRetarget::HumanoidRetarget(const Skeleton& s, double hip_height) : hip_height_(hip_height) {
  joint_.fill(-1);
  const auto names = unity_humanoid_names(s);
  for (size_t j = 0; j < names.size(); ++j)
    if (!names[j].empty())
      if (const int b = human_bone_from_name(names[j].c_str()); b >= 0) joint_[static_cast<size_t>(b)] = static_cast<int>(j);
  if (!has(kHips)) joint_[kHips] = 0;
  for (int b = 0; b < kHumanBones; ++b) {
    int p = human_bone_parent(b);
    while (p >= 0 && !has(p)) p = human_bone_parent(p);
    present_parent_[static_cast<size_t>(b)] = p;
  }

  // Pose the rest skeleton in the T-pose, bone by bone from the hips outwards (source order puts
  // parents first), each turn carrying the joint's subtree with it.
  const size_t n = s.joints.size();
  tpose_.resize(n);
  for (size_t j = 0; j < n; ++j) tpose_.translation[j] = s.joints[j].offset;
  std::vector<int> order;
  for (int b = 0; b < kHumanBones; ++b)
    if (has(b)) order.push_back(b);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return joint_[static_cast<size_t>(a)] < joint_[static_cast<size_t>(b)]; });
  // The bone the shoulders hang from; its twist is fixed by the line between them.
  const int shoulder_parent = present_parent(index_of(has(index_of(HumanBone::LeftShoulder)) ? HumanBone::LeftShoulder : HumanBone::LeftUpperArm));
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  auto position_of = [&](std::initializer_list<HumanBone> candidates) -> const Eigen::Vector3d* {
    for (HumanBone c : candidates)
      if (has(index_of(c))) return &pos[static_cast<size_t>(source_joint(index_of(c)))];
    return nullptr;
  };
  for (int b : order) {
    forward_kinematics(s, tpose_, pos, rot);
    const auto j = static_cast<size_t>(joint_[static_cast<size_t>(b)]);
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    if (const int t = chain_target(b); t >= 0) {
      dir = pos[static_cast<size_t>(t)] - pos[j];
    } else {  // a chain's end: its end site, or where its children lie on average
      Eigen::Vector3d local = s.joints[j].has_end_site ? s.joints[j].end_site : Eigen::Vector3d::Zero();
      for (size_t c = j + 1; c < n && !s.joints[j].has_end_site; ++c)
        if (s.joints[c].parent == static_cast<int>(j)) local += s.joints[c].offset;
      dir = rot[j] * local;
      leaf_length_[static_cast<size_t>(b)] = local.norm();
    }
    Eigen::Quaterniond turn = swing(dir, human_bone_rest_direction(b));
    const Eigen::Vector3d* l = nullptr;
    const Eigen::Vector3d* r = nullptr;
    if (b == kHips) {
      l = position_of({HumanBone::LeftUpperLeg}), r = position_of({HumanBone::RightUpperLeg});
    } else if (b == shoulder_parent) {
      l = position_of({HumanBone::LeftShoulder, HumanBone::LeftUpperArm}), r = position_of({HumanBone::RightShoulder, HumanBone::RightUpperArm});
    }
    if (l && r && dir.norm() > 1e-12) turn = align_frame(*l - *r, dir);
    const int p = s.joints[j].parent;
    const Eigen::Quaterniond parent = p < 0 ? Eigen::Quaterniond::Identity() : rot[static_cast<size_t>(p)];
    tpose_.rotation[j] = (parent.conjugate() * turn * rot[j]).normalized();
  }
  forward_kinematics(s, tpose_, pos, rot);
  for (int b = 0; b < kHumanBones; ++b)
    tpose_pos_[static_cast<size_t>(b)] = has(b) ? pos[static_cast<size_t>(source_joint(b))] : Eigen::Vector3d::Zero();
  for (int b = 0; b < kHumanBones; ++b)
    tpose_world_inv_[static_cast<size_t>(b)] = has(b) ? rot[static_cast<size_t>(source_joint(b))].conjugate() : Eigen::Quaterniond::Identity();

  // The scale makes the legs the target's length: the hips' height above the ankles in the T-pose
  // (feet differ more between rigs than legs do, so they are left out).
  const Skeleton reference = reference_humanoid(hip_height > 0 ? hip_height : 1.0);
  Pose ref_pose;
  ref_pose.resize(reference.joints.size());
  for (size_t j = 0; j < reference.joints.size(); ++j) ref_pose.translation[j] = reference.joints[j].offset;
  std::vector<Eigen::Vector3d> ref_pos;
  std::vector<Eigen::Quaterniond> ref_rot;
  forward_kinematics(reference, ref_pose, ref_pos, ref_rot);
  const int ankle = index_of(has(index_of(HumanBone::LeftFoot)) ? HumanBone::LeftFoot : HumanBone::RightFoot);
  const double legs = has(ankle) ? pos[static_cast<size_t>(source_joint(kHips))].y() - pos[static_cast<size_t>(source_joint(ankle))].y() : 0;
  const double unit = s.rest_height() > 5.0 ? 0.01 : 1.0;
  scale_ = hip_height > 0 && legs > 1e-9 ? (hip_height - ref_pos[static_cast<size_t>(ankle)].y()) / legs : unit;
  if (hip_height <= 0) hip_height_ = pos[static_cast<size_t>(source_joint(kHips))].y() * unit;
}

std::string HumanoidRetarget::missing_required() const {
  std::string out;
  for (int b = 0; b < kHumanBones; ++b)
    if (human_bone_required(b) && !has(b)) out += (out.empty() ? "" : ", ") + std::string(human_bone_name(static_cast<HumanBone>(b)));
  return out;
}

Skeleton HumanoidRetarget::humanoid_rig() const {
  Skeleton rig = reference_humanoid(hip_height_);
  for (int b = 0; b < kHumanBones; ++b) {
    Joint& j = rig.joints[static_cast<size_t>(b)];
    const int p = present_parent(b);
    if (p >= 0) j.offset = has(b) ? Eigen::Vector3d((tpose_pos_[static_cast<size_t>(b)] - tpose_pos_[static_cast<size_t>(p)]) * scale_) : Eigen::Vector3d::Zero();
    if (j.has_end_site) j.end_site = human_bone_rest_direction(b) * leaf_length_[static_cast<size_t>(b)] * scale_;
  }
  return rig;
}

void HumanoidRetarget::retarget(const std::vector<Eigen::Vector3d>& pos, const std::vector<Eigen::Quaterniond>& rot,
                                HumanoidPose& out) const {
  std::array<Eigen::Quaterniond, kHumanBones> world;
  for (int b = 0; b < kHumanBones; ++b) {
    const auto bi = static_cast<size_t>(b);
    out.local[bi] = Eigen::Quaterniond::Identity();
    if (!has(b)) {
      world[bi] = present_parent(b) >= 0 ? world[static_cast<size_t>(present_parent(b))] : Eigen::Quaterniond::Identity();
      continue;
    }
    const auto j = static_cast<size_t>(joint_[bi]);
    Eigen::Quaterniond w = rot[j] * tpose_world_inv_[bi];
    if (const int t = chain_target(b); t >= 0)
      w = swing(w * human_bone_rest_direction(b), pos[static_cast<size_t>(t)] - pos[j]) * w;
    world[bi] = w.normalized();
    const int p = present_parent(b);
    out.local[bi] = p < 0 ? world[bi] : (world[static_cast<size_t>(p)].conjugate() * world[bi]).normalized();
  }
  out.hips = pos[static_cast<size_t>(joint_[kHips])] * scale_;
}

}  // namespace d2m
