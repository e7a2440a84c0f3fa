// Tests on the real motion capture in ../shared/data/mocap (never committed). They skip when it is
// absent and fail when D2M_REQUIRE_DATA=1.
#include <gtest/gtest.h>

#include <filesystem>

#include "offline/formats/bvh_reader.hpp"
#include "offline/motion/motion_analysis.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/motion/pose.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {
namespace fs = std::filesystem;

std::vector<fs::path> bvh_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".bvh") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(MocapData, EveryFileRoundTripsToPrintPrecision) {
  D2M_REQUIRE_SHARED_DATA("mocap");
  const auto files = bvh_files(test::shared_data() / "mocap");
  ASSERT_GE(files.size(), 40u);
  for (const auto& f : files) {
    const MotionClip a = read_bvh_file(f.string());
    const MotionClip b = read_bvh(bvh_string(a), f.string() + " (rewritten)");
    ASSERT_EQ(a.skeleton.signature(), b.skeleton.signature()) << f;
    ASSERT_EQ(a.frames, b.frames) << f;
    ASSERT_EQ(a.frame_time, b.frame_time) << f;
    double worst = 0;
    for (size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
    EXPECT_LE(worst, 5.000001e-7) << f;  // six decimals, as the files print
  }
}

TEST(MocapData, SalsaKeyframeRatesAreThoseOfADancer) {
  D2M_REQUIRE_SHARED_DATA("mocap/cmu-salsa");
  for (const auto& f : bvh_files(test::shared_data() / "mocap" / "cmu-salsa")) {
    MotionClip c = read_bvh_file(f.string());
    c.frame_time = 1.0 / 60.0;  // captured at 60 fps although the header says 120
    const auto a = analyze_motion(c, 60.0);
    const double rate = a.keyframes.size() / c.duration_s();
    EXPECT_GE(rate, 1.0) << f;
    EXPECT_LE(rate, 4.0) << f;
  }
}

TEST(MocapData, EverySkeletonBuildsADatabase) {
  D2M_REQUIRE_SHARED_DATA("mocap");
  for (const char* sub : {"cmu-modern", "bandai-nc"}) {
    const auto db = open_motion_library((test::shared_data() / "mocap" / sub).string());
    EXPECT_FALSE(db.clips.empty()) << sub;
    for (const auto& c : db.clips) EXPECT_GE(c.keyframes.size(), 2u) << c.name;
    EXPECT_GT(db.feature_joints.size(), 8u) << sub;
    // Fingers, face and twist bones carry no weight.
    for (size_t j = 0; j < db.skeleton.joints.size(); ++j) {
      const auto& n = db.skeleton.joints[j].name;
      if (n.find("Twist") != std::string::npos || n.find("Finger") != std::string::npos || n.find("Thumb") != std::string::npos) {
        EXPECT_EQ(db.joint_weights[j], 0.0f) << n;
      }
    }
  }
}

TEST(MocapData, ClipsOnDifferentRigsMakeOneLibraryOnTheHumanoid) {
  D2M_REQUIRE_SHARED_DATA("mocap");
  const auto dir = test::temp_dir("mix");
  const fs::path mocap = test::shared_data() / "mocap";
  const auto r = test::run_d2m("motion-db build " + (mocap / "bandai-nc").string() + " " + (mocap / "cmu-salsa" / "60_01_scaled.bvh").string() + " " +
                               (mocap / "cmu-modern" / "005_02.bvh").string() + " -o " + (dir / "x.d2mdb").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto db = open_motion_library((dir / "x.d2mdb").string());
  EXPECT_EQ(db.clips.size(), 3u);
  EXPECT_EQ(db.skeleton.joints.size(), 22u);
  EXPECT_EQ(db.skeleton.find("LeftUpperLeg"), 14);
  EXPECT_GT(db.transitions.size(), 0u);
  // All three dancers stand on the one rig: the head well above the hips, the hips above the feet.
  Pose p;
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  for (size_t c = 0; c < db.clips.size(); ++c) {
    db.pose(static_cast<int>(c), db.clips[c].frames / 2, p);
    forward_kinematics(db.skeleton, p, pos, rot);
    EXPECT_GT(pos[5].y(), pos[0].y() + 0.3) << db.clips[c].name;
    EXPECT_GT(pos[0].y(), pos[16].y() + 0.4) << db.clips[c].name;
  }
  // A rig without a humanoid's bones cannot join them.
  test::write_text(dir / "stick.bvh",
                   "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT b\n {\n  OFFSET 0 1 0\n"
                   "  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: 0.01\n"
                   "0 0 0 0 0 0 0 0 0\n0 0 0 1 0 0 0 0 0\n0 0 0 2 0 0 0 0 0\n");
  const auto bad = test::run_d2m("motion-db build " + (mocap / "cmu-salsa" / "60_01_scaled.bvh").string() + " " + (dir / "stick.bvh").string() +
                                 " -o " + (dir / "y.d2mdb").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("different skeletons"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("LeftUpperLeg"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "y.d2mdb"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace d2m
