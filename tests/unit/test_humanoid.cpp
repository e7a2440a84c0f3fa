// The canonical humanoid and the retargeting onto it, on the built-in dancer's rig; the capture rigs
// (salsa, modern dance on Character Creator, Bandai) are in tests/data/test_humanoid_data.cpp.
#include <gtest/gtest.h>

#include "builtin_db.hpp"
#include "humanoid_expect.hpp"
#include "rt/motion/humanoid_map.hpp"

namespace d2m {
namespace {

TEST(Humanoid, ReferenceIsATPoseFacingPlusZWithItsHipsAtTheAskedHeight) {
  const Skeleton ref = reference_humanoid(1.0);
  Pose p;
  p.resize(ref.joints.size());
  for (size_t j = 0; j < ref.joints.size(); ++j) p.translation[j] = ref.joints[j].offset;
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  forward_kinematics(ref, p, pos, rot);
  auto at = [&](HumanBone b) { return pos[static_cast<size_t>(index_of(b))]; };
  EXPECT_DOUBLE_EQ(at(HumanBone::Hips).y(), 1.0);
  EXPECT_GT(at(HumanBone::LeftHand).x(), 0.5);   // its left towards +x
  EXPECT_LT(at(HumanBone::RightHand).x(), -0.5);
  EXPECT_NEAR(at(HumanBone::LeftHand).y(), at(HumanBone::LeftUpperArm).y(), 1e-12);  // arms level
  EXPECT_GT(at(HumanBone::LeftToes).z(), at(HumanBone::LeftFoot).z());  // feet forward
  EXPECT_GT(at(HumanBone::LeftToes).y(), 0.0);
  EXPECT_LT(at(HumanBone::LeftToes).y(), 0.05);
  EXPECT_EQ(human_bone_from_name("RightLowerLeg"), index_of(HumanBone::RightLowerLeg));
  EXPECT_EQ(human_bone_from_name("Tail"), -1);
}

TEST(Humanoid, TheHipsAreWhereTheLegsAndSpinePartNotTheFirstJoint) {
  // Bandai's shape: a floor-level root above the hips; Character Creator's: a pelvis helper carries the legs.
  Skeleton s;
  auto add = [&](const char* name, int parent) {
    Joint j;
    j.name = name;
    j.parent = parent;
    s.joints.push_back(j);
    return static_cast<int>(s.joints.size()) - 1;
  };
  const int root = add("joint_Root", -1), hips = add("CC_Base_Hip", root), pelvis = add("CC_Base_Pelvis", hips);
  add("CC_Base_L_Thigh", pelvis), add("CC_Base_R_Thigh", pelvis);
  const int waist = add("CC_Base_Waist", hips);
  add("CC_Base_Head", waist);
  s.index_channels();
  const auto names = unity_humanoid_names(s);
  EXPECT_EQ(names[static_cast<size_t>(hips)], "Hips");
  EXPECT_EQ(names[static_cast<size_t>(root)], "");
  EXPECT_EQ(names[static_cast<size_t>(pelvis)], "");
  EXPECT_EQ(names[static_cast<size_t>(waist)], "Spine");
}

TEST(Humanoid, BuiltInDancerRebuildsOnTheReferenceAvatar) {
  const MotionDatabase& db = test::builtin_db();
  std::vector<Pose> frames;
  for (size_t c = 0; c < db.clips.size(); ++c)
    for (int f = 0; f < db.clips[c].frames; f += 2) db.pose(static_cast<int>(c), f, frames.emplace_back());
  test::expect_humanoid_floors("built-in", db.skeleton, frames);
}

}  // namespace
}  // namespace d2m
