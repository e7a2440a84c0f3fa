// BVH that importers read alike: each rig's clip, exported by d2m on its own rig and on the canonical humanoid, is loaded by a real importer — three.js's
// BVHLoader from Debian's libjs-three under nodejs — and every joint's world position it computes must be
// the one d2m's forward kinematics gives the source clip, within 1 mm. The built-in rig needs no data;
// the CMU salsa, CMU modern-dance (Character Creator) and Bandai rigs come from ../shared/data.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "offline/formats/bvh_reader.hpp"
#include "offline/motion/procedural_dancer.hpp"
#include "rt/core/error.hpp"
#include "rt/motion/bvh_export.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/motion/humanoid_clip.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {
namespace fs = std::filesystem;

constexpr const char* kThree = "/usr/share/javascript/three";

// The largest distance, in metres, between three.js's joint positions for the exported file and d2m's
// for the source clip, over a few frames spread over the clip.
double worst_mm(const MotionClip& source, const BvhExportOptions& opt, const fs::path& dir, std::string* why) {
  const MotionClip out = export_clip(source, opt);
  const fs::path file = dir / (out.name + ".bvh");
  write_bvh_file(file.string(), out);
  std::vector<int> frames;
  for (int k = 0; k < 5; ++k) frames.push_back(k * (source.frames - 1) / 4);
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&& here.
  std::string cmd = std::string("node ") + D2M_SOURCE_DIR + "/tests/support/three_bvh_positions.js " + file.string() + " " + kThree;
  for (int f : frames) cmd.append(" ").append(std::to_string(f));
  const auto r = test::run_shell(cmd + " 2>&1");
  if (r.exit_code != 0) return *why = r.output, 1e9;
  const auto j = nlohmann::json::parse(r.output);
  if (j["names"].size() != source.skeleton.joints.size()) return *why = "joint count " + std::to_string(j["names"].size()), 1e9;
  const double to_m = export_scale(source.skeleton, BvhExportOptions::Units::metres);
  const double scale = export_scale(source.skeleton, opt.units);
  double worst = 0;
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Quaterniond> q;
  for (size_t k = 0; k < frames.size(); ++k) {
    forward_kinematics(source.skeleton, source.pose(frames[k]), p, q);
    const auto& row = j["frames"][k];
    for (size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector3d three(row[3 * i].get<double>(), row[3 * i + 1].get<double>(), row[3 * i + 2].get<double>());
      const double d = (three / scale - p[i]).norm() * to_m * 1000.0;
      if (d > worst) {
        worst = d;
        *why = source.skeleton.joints[i].name + " at frame " + std::to_string(frames[k]);
      }
    }
  }
  return worst;
}

TEST(BvhImporters, ThreeJsPlacesEveryJointOfTheBuiltinRigWhereD2mDoes) {
  const auto dir = test::temp_dir("three-builtin");
  MotionClip clip = generate_dance_clip({.bpm = 120, .seconds = 4, .fps = 60, .seed = 3}).clip;
  clip.name = "builtin";
  std::string why;
  EXPECT_LE(worst_mm(clip, {}, dir, &why), 1.0) << why;
  MotionClip humanoid = humanoid_clip(clip);
  humanoid.name = "humanoid";
  EXPECT_LE(worst_mm(humanoid, {}, dir, &why), 1.0) << "on the humanoid: " << why;
  // In centimetres and resampled to 30 fps, the frames that fall on source frames still match.
  BvhExportOptions cm{BvhExportOptions::Units::centimetres, 30};
  const MotionClip out = export_clip(clip, cm);
  EXPECT_EQ(out.frames, (clip.frames - 1) / 2 + 1);
  std::vector<Eigen::Vector3d> a, b;
  std::vector<Eigen::Quaterniond> q;
  forward_kinematics(clip.skeleton, clip.pose(40), a, q);
  forward_kinematics(out.skeleton, out.pose(20), b, q);
  const double to_cm = export_scale(clip.skeleton, BvhExportOptions::Units::centimetres);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_LE((a[i] * to_cm - b[i]).norm(), 0.01) << clip.skeleton.joints[i].name;
  EXPECT_THROW(export_clip(MotionClip{}, {}), InputError);
  fs::remove_all(dir);
}

TEST(BvhImporters, ThreeJsPlacesEveryJointOfEachCaptureRigWhereD2mDoes) {
  D2M_REQUIRE_SHARED_DATA("mocap");
  const auto dir = test::temp_dir("three-rigs");
  const fs::path mocap = test::shared_data() / "mocap";
  for (const char* f : {"cmu-salsa/60_01_scaled.bvh", "cmu-modern/005_02.bvh", "bandai-nc/dataset-1_dance-short_normal_001.bvh"}) {
    ASSERT_TRUE(fs::exists(mocap / f)) << f;
    MotionClip clip = read_bvh_file((mocap / f).string());
    clip.name = fs::path(f).stem().string();
    for (auto units : {BvhExportOptions::Units::source, BvhExportOptions::Units::metres}) {
      std::string why;
      EXPECT_LE(worst_mm(clip, {units, 0}, dir, &why), 1.0) << f << ": " << why;
    }
    MotionClip humanoid = humanoid_clip(clip);  // what d2m dance writes by default
    humanoid.name = "humanoid";
    std::string why;
    EXPECT_LE(worst_mm(humanoid, {}, dir, &why), 1.0) << f << " on the humanoid: " << why;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace d2m
