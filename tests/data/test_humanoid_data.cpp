// The capture rigs on the canonical humanoid: CMU salsa (its own T-pose rest), modern dance on a
// Character Creator rig (bones resting along +Y, root positions added to the OFFSET) and the Bandai rig
// (bones resting along +X, a floor-level root). Each whole clip is rebuilt on the reference avatar.
#include <gtest/gtest.h>

#include "humanoid_expect.hpp"
#include "offline/formats/bvh_reader.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

void check_clip(const std::string& rig, const std::string& relative) {
  const MotionClip clip = read_bvh_file((test::shared_data() / relative).string());
  std::vector<Pose> frames;
  for (int f = 0; f < clip.frames; ++f) frames.push_back(clip.pose(f));
  test::expect_humanoid_floors(rig, clip.skeleton, frames);
}

TEST(HumanoidData, SalsaRebuildsOnTheReferenceAvatar) {
  D2M_REQUIRE_SHARED_DATA("mocap/cmu-salsa");
  check_clip("salsa", "mocap/cmu-salsa/60_01_scaled.bvh");
}

TEST(HumanoidData, CharacterCreatorModernDanceRebuildsOnTheReferenceAvatar) {
  D2M_REQUIRE_SHARED_DATA("mocap/cmu-modern");
  check_clip("modern (CC)", "mocap/cmu-modern/005_02.bvh");
}

TEST(HumanoidData, BandaiRebuildsOnTheReferenceAvatar) {
  D2M_REQUIRE_SHARED_DATA("mocap/bandai-nc");
  check_clip("Bandai", "mocap/bandai-nc/dataset-1_dance-short_normal_001.bvh");
}

}  // namespace
}  // namespace d2m
