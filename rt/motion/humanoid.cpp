#include "humanoid.hpp"

#include <cstring>

namespace d2m {
namespace {

struct BoneInfo {
  const char* name;
  int parent;
  bool required;
  double dx, dy, dz;  // rest direction (normalised on use)
  double length;      // to the next bone down the chain, as a fraction of the hip height (reference humanoid)
};

// Lengths: a 1.75 m adult with the hips at 0.93 m (Winter's segment proportions, rounded).
constexpr double kFootDown = 0.5, kFootForward = 0.866;
constexpr BoneInfo kBones[kHumanBones] = {
    {"Hips", -1, true, 0, 1, 0, 0.11},
    {"Spine", 0, true, 0, 1, 0, 0.13},
    {"Chest", 1, false, 0, 1, 0, 0.13},
    {"UpperChest", 2, false, 0, 1, 0, 0.15},
    {"Neck", 3, false, 0, 1, 0, 0.10},
    {"Head", 4, true, 0, 1, 0, 0.22},
    {"LeftShoulder", 3, false, 1, 0, 0, 0.17},
    {"LeftUpperArm", 6, true, 1, 0, 0, 0.30},
    {"LeftLowerArm", 7, true, 1, 0, 0, 0.27},
    {"LeftHand", 8, true, 1, 0, 0, 0.19},
    {"RightShoulder", 3, false, -1, 0, 0, 0.17},
    {"RightUpperArm", 10, true, -1, 0, 0, 0.30},
    {"RightLowerArm", 11, true, -1, 0, 0, 0.27},
    {"RightHand", 12, true, -1, 0, 0, 0.19},
    {"LeftUpperLeg", 0, true, 0, -1, 0, 0.45},
    {"LeftLowerLeg", 14, true, 0, -1, 0, 0.44},
    {"LeftFoot", 15, true, 0, -kFootDown, kFootForward, 0.16},
    {"LeftToes", 16, false, 0, 0, 1, 0.06},
    {"RightUpperLeg", 0, true, 0, -1, 0, 0.45},
    {"RightLowerLeg", 18, true, 0, -1, 0, 0.44},
    {"RightFoot", 19, true, 0, -kFootDown, kFootForward, 0.16},
    {"RightToes", 20, false, 0, 0, 1, 0.06},
};

}  // namespace

const char* human_bone_name(HumanBone b) { return kBones[index_of(b)].name; }

int human_bone_from_name(const char* name) {
  for (int b = 0; b < kHumanBones; ++b)
    if (std::strcmp(kBones[b].name, name) == 0) return b;
  return -1;
}

int human_bone_parent(int b) { return kBones[b].parent; }

int human_bone_chain_next(int b) {
  static constexpr int kNext[kHumanBones] = {1, 2, 3, 4, 5, -1, 7, 8, 9, -1, 11, 12, 13, -1, 15, 16, 17, -1, 19, 20, 21, -1};
  return kNext[b];
}
bool human_bone_required(int b) { return kBones[b].required; }

Eigen::Vector3d human_bone_rest_direction(int b) {
  return Eigen::Vector3d(kBones[b].dx, kBones[b].dy, kBones[b].dz).normalized();
}

Skeleton reference_humanoid(double hip_height) {
  // The legs hang from the hip sockets, the shoulders from the top of the upper chest, beside the neck.
  const double h = hip_height;
  Skeleton s;
  s.joints.resize(kHumanBones);
  for (int b = 0; b < kHumanBones; ++b) {
    Joint& j = s.joints[static_cast<size_t>(b)];
    j.name = kBones[b].name;
    j.parent = kBones[b].parent;
    for (auto c : {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}) j.channels.push_back(c);
    if (j.parent < 0) {
      j.offset = Eigen::Vector3d(0, h, 0);
      j.channels.insert(j.channels.begin(), {Channel::Xposition, Channel::Yposition, Channel::Zposition});
    } else {
      const int p = j.parent;
      j.offset = human_bone_rest_direction(p) * kBones[p].length * h;
    }
    const bool is_leg = b == index_of(HumanBone::LeftUpperLeg) || b == index_of(HumanBone::RightUpperLeg);
    const bool is_shoulder = b == index_of(HumanBone::LeftShoulder) || b == index_of(HumanBone::RightShoulder);
    if (is_leg) j.offset = Eigen::Vector3d(b == index_of(HumanBone::LeftUpperLeg) ? 0.09 * h : -0.09 * h, 0, 0);
    if (is_shoulder) j.offset = Eigen::Vector3d(b == index_of(HumanBone::LeftShoulder) ? 0.02 * h : -0.02 * h, 0.13 * h, 0);
  }
  // Leaves end where their chains would go on.
  for (int b : {index_of(HumanBone::Head), index_of(HumanBone::LeftHand), index_of(HumanBone::RightHand), index_of(HumanBone::LeftToes),
                index_of(HumanBone::RightToes)}) {
    Joint& j = s.joints[static_cast<size_t>(b)];
    j.has_end_site = true;
    j.end_site = human_bone_rest_direction(b) * kBones[b].length * h;
  }
  s.index_channels();
  return s;
}

}  // namespace d2m
