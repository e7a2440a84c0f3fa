#pragma once
// The floors every rig meets on the canonical humanoid (issue 14), as gtest expectations.
#include <gtest/gtest.h>

#include <cstdio>

#include "humanoid_check.hpp"

namespace d2m::test {

inline void expect_humanoid_floors(const std::string& rig, const Skeleton& s, const std::vector<Pose>& frames) {
  const HumanoidRetarget r(s);
  // The source rig posed in the T-pose is one: every bone points along its canonical rest direction.
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  forward_kinematics(s, r.source_tpose(), pos, rot);
  for (int b = 0; b < kHumanBones; ++b) {
    if (!r.has(b)) continue;
    const Eigen::Vector3d d = source_direction(s, r, b, pos, rot);
    if (d.norm() < 1e-9) continue;
    EXPECT_GT(d.normalized().dot(human_bone_rest_direction(b)), std::cos(0.5 * M_PI / 180)) << rig << " " << human_bone_name(static_cast<HumanBone>(b));
  }
  // ... and a T-pose frame sends identity rotations.
  HumanoidPose h;
  r.retarget(pos, rot, h);
  for (int b = 0; b < kHumanBones; ++b)
    EXPECT_LT(h.local[static_cast<size_t>(b)].vec().norm(), 1e-6) << rig << " " << human_bone_name(static_cast<HumanBone>(b));
  for (HumanBone must : {HumanBone::Hips, HumanBone::Spine, HumanBone::Head, HumanBone::LeftUpperArm, HumanBone::RightLowerArm, HumanBone::LeftHand,
                         HumanBone::LeftUpperLeg, HumanBone::RightLowerLeg, HumanBone::RightFoot})
    EXPECT_TRUE(r.has(index_of(must))) << rig << " " << human_bone_name(must);
  // Over the clip, an avatar rebuilt from the rotations points its bones where the source's go. On one
  // with the source's proportions the feet are where the source's are; on the generic reference avatar
  // they differ by what its legs and feet differ by (reported, not a floor: no sender can know that).
  const HumanoidCheck c = check_humanoid(s, frames, r.humanoid_rig());
  const HumanoidCheck generic = check_humanoid(s, frames, reference_humanoid());
  ASSERT_FALSE(c.angle_deg.empty());
  const double worst = *std::max_element(c.angle_deg.begin(), c.angle_deg.end());
  const double worst_generic = *std::max_element(generic.angle_deg.begin(), generic.angle_deg.end());
  std::printf("%s: %zu frames, bone directions median %.2g deg, max %.2g deg (generic avatar: median %.2g, max %.2g); "
              "a foot on the floor in %d frames, worst %.1f cm from the source's (generic avatar: %.1f cm)\n",
              rig.c_str(), frames.size(), median(c.angle_deg), worst, median(generic.angle_deg), worst_generic, c.foot_frames, c.worst_foot_m * 100,
              generic.worst_foot_m * 100);
  EXPECT_LE(median(c.angle_deg), 5.0) << rig;
  EXPECT_LE(worst, 15.0) << rig;
  EXPECT_LE(median(generic.angle_deg), 5.0) << rig;
  EXPECT_LE(worst_generic, 15.0) << rig;
  EXPECT_GT(c.foot_frames, frames.size() / 10) << rig << ": a dance with no foot on the floor tells nothing about the feet";
  EXPECT_LE(c.worst_foot_m, 0.03) << rig;
}

}  // namespace d2m::test
