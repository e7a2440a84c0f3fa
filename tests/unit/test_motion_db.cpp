// The motion database: contents, the file format's checks, skeleton mixing, transitions.
#include <gtest/gtest.h>
#include <limits>
#include <cstring>
#include <chrono>
#include <zlib.h>

#include "offline/formats/bvh_reader.hpp"
#include "offline/motion/motion_db_builder.hpp"
#include "offline/motion/motion_library.hpp"
#include "offline/motion/procedural_dancer.hpp"
#include "rt/core/error.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

std::vector<ClipInput> small_library() {
  std::vector<ClipInput> in;
  for (std::uint32_t s = 1; s <= 3; ++s)
    in.push_back({generate_dance_clip({.bpm = 100.0 + 10 * s, .seconds = 12, .fps = 60, .seed = s}).clip, "test"});
  return in;
}

const MotionDatabase& small_db() {
  static const MotionDatabase db = build_motion_db(small_library());
  return db;
}

TEST(MotionDb, HoldsKeyframesFeaturesAndTransitions) {
  const auto& db = small_db();
  ASSERT_EQ(db.clips.size(), 3u);
  for (const auto& c : db.clips) {
    EXPECT_GT(c.keyframes.size(), 15u);
    EXPECT_EQ(c.intensity.size() + 1, c.keyframes.size());
    EXPECT_EQ(c.features.size(), static_cast<size_t>(c.frames) * db.feature_stride());
  }
  EXPECT_GT(db.feature_joints.size(), 10u);
  EXPECT_EQ(db.translating_joints, std::vector<std::int32_t>{0});
  ASSERT_FALSE(db.transitions.empty());
  for (const auto& t : db.transitions) {
    EXPECT_LE(t.pose_cost, db.thresholds.max_pose);
    EXPECT_LE(t.velocity_cost, db.thresholds.max_velocity);
    // The stored cost is what the features say.
    const auto c = seam_cost(db.features(t.from_clip, db.clips[t.from_clip].keyframes[t.from_key]),
                             db.features(t.to_clip, db.clips[t.to_clip].keyframes[t.to_key]), db.feature_joints.size());
    EXPECT_FLOAT_EQ(c.pose, t.pose_cost);
  }
}

TEST(MotionDb, PosesMatchTheSourceClip) {
  const auto in = small_library();
  const auto& db = small_db();
  Pose p;
  db.pose(1, 100, p);
  const Pose src = in[1].clip.pose(100);
  for (size_t j = 0; j < p.rotation.size(); ++j) {
    EXPECT_LT(p.rotation[j].angularDistance(src.rotation[j]), 1e-5);
    EXPECT_LT((p.translation[j] - src.translation[j]).norm(), 1e-4);
  }
}

TEST(MotionDb, FeaturesIgnoreHeadingAndPosition) {
  // The same clip turned 90 degrees and moved across the floor has the same features.
  auto in = small_library();
  ClipInput turned = in[0];
  turned.clip.name = "turned";
  for (int f = 0; f < turned.clip.frames; ++f) {
    Pose p = turned.clip.pose(f);
    p.rotation[0] = Eigen::Quaterniond(Eigen::AngleAxisd(1.5707963, Eigen::Vector3d::UnitY())) * p.rotation[0];
    p.translation[0] = Eigen::AngleAxisd(1.5707963, Eigen::Vector3d::UnitY()) * p.translation[0] + Eigen::Vector3d(300, 0, -50);
    pose_to_channels(turned.clip.skeleton, p, f ? turned.clip.frame(f - 1) : nullptr, turned.clip.frame(f));
  }
  const auto db = build_motion_db({in[0], turned});
  const float* a = db.features(0, 200);
  const float* b = db.features(1, 200);
  for (size_t i = 0; i < db.feature_stride(); ++i) EXPECT_NEAR(a[i], b[i], 1e-3) << i;
}

TEST(MotionDb, SaveLoadRoundTrip) {
  const auto dir = test::temp_dir("db");
  const auto path = (dir / "lib.d2mdb").string();
  save_motion_db(path, small_db());
  const auto back = load_motion_db(path);
  EXPECT_EQ(serialize_motion_db(back), serialize_motion_db(small_db()));
}

TEST(MotionDb, CorruptTruncatedAndWrongVersionAreClearErrors) {
  const std::string bytes = serialize_motion_db(small_db());
  auto expect = [](const std::string& b, const std::string& what) {
    try {
      deserialize_motion_db(b, "lib.d2mdb");
      FAIL() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  expect(flipped, "checksum");
  expect(bytes.substr(0, bytes.size() - 100), "truncated");
  expect(bytes.substr(0, 10), "bad magic");
  std::string version = bytes;
  version[8] = 99;
  expect(version, "version 99");
  expect("hello world, not a database", "bad magic");
}

// Each structural fault written by the serializer itself, so the checksum is valid and only the
// structural checks can refuse it.
TEST(MotionDb, StructuralFaultsWithAValidChecksumAreRefusedByName) {
  auto expect = [](MotionDatabase db, const std::string& what) {
    try {
      deserialize_motion_db(serialize_motion_db(db), "lib.d2mdb");
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
    }
  };
  ASSERT_FALSE(small_db().transitions.empty());
  MotionDatabase db = small_db();
  db.transitions[0].to_clip = 99;
  expect(db, "transition refers to a clip or keyframe that does not exist");
  db = small_db();
  db.transitions.back().from_key = 1u << 30;
  expect(db, "transition refers to a clip or keyframe that does not exist");
  db = small_db();
  std::swap(db.clips[1].keyframes[0], db.clips[1].keyframes[1]);
  expect(db, "keyframes out of order or range");
  db = small_db();
  db.clips[0].keyframes.back() = db.clips[0].frames;
  expect(db, "keyframes out of order or range");
  db = small_db();
  db.clips[2].fps = 0;
  expect(db, "invalid fps or frame count");
  db = small_db();
  db.feature_joints[0] = 10000;
  expect(db, "feature joint index out of range");
  db = small_db();
  db.clips[0].rotations.pop_back();
  expect(db, "rotations has the wrong size");
  db = small_db();
  db.clips[0].intensity.push_back(1.0f);
  expect(db, "intensity has the wrong size");
  db = small_db();
  db.clips[1].rotations[7] = std::numeric_limits<float>::quiet_NaN();
  expect(db, "rotations holds a value that is not a finite number");
  db = small_db();
  db.clips[0].features[3] = std::numeric_limits<float>::infinity();
  expect(db, "features holds a value that is not a finite number");
  db = small_db();
  db.height = std::numeric_limits<double>::quiet_NaN();
  expect(db, "implausible skeleton height");
  db = small_db();
  db.skeleton.joints[2].parent = 5;
  expect(db, "joint 2 has an invalid parent");
  // Bytes after the transition table, the checksum made to match them.
  std::string bytes = serialize_motion_db(small_db());
  bytes += "extra";
  std::string_view payload(bytes.data() + 32, bytes.size() - 32);
  const std::uint64_t n = payload.size();
  const auto crc = static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(payload.data()), static_cast<uInt>(payload.size())));
  std::memcpy(bytes.data() + 16, &n, 8);
  std::memcpy(bytes.data() + 24, &crc, 4);
  try {
    deserialize_motion_db(bytes, "lib.d2mdb");
    ADD_FAILURE() << "accepted trailing bytes";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trailing bytes"), std::string::npos) << e.what();
  }
}

TEST(MotionDb, AHeaderClaimingGigabytesIsRefusedBeforeAnythingIsRead) {
  const auto dir = test::temp_dir("db-claim");
  std::string bytes = serialize_motion_db(small_db()).substr(0, 4096);
  const std::uint64_t two_gb = 2ull << 30;
  std::memcpy(bytes.data() + 16, &two_gb, 8);
  test::write_text(dir / "claim.d2mdb", bytes);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = test::run_d2m("motion-db info " + (dir / "claim.d2mdb").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("claim.d2mdb: truncated or padded: header says 2147483648 payload bytes, file has 4064"), std::string::npos) << r.output;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  test::write_text(dir / "text.d2mdb", "D2M but not really");
  EXPECT_NE(test::run_d2m("motion-db info " + (dir / "text.d2mdb").string()).output.find("bad magic"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(MotionDb, MixedSkeletonsGoOntoTheHumanoidAndOneWithoutItsBonesIsRefused) {
  auto in = small_library();
  const size_t before = in.size();
  ClipInput other = in[0];
  other.clip.name = "other_rig";
  other.clip.skeleton.joints[3].name = "Neck2";  // another rig, still a humanoid by its names
  in.push_back(other);
  const MotionDatabase db = build_motion_db(in);
  EXPECT_EQ(db.clips.size(), before + 1);
  EXPECT_EQ(db.skeleton.joints.size(), 22u);
  EXPECT_EQ(db.skeleton.joints[0].name, "Hips");
  ClipInput stick = in[0];
  stick.clip.name = "stick_rig";
  for (auto& j : stick.clip.skeleton.joints) j.name = "bone" + std::to_string(&j - stick.clip.skeleton.joints.data());
  in.push_back(stick);
  try {
    build_motion_db(in);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stick_rig has no"), std::string::npos) << e.what();
  }
}

TEST(MotionDb, BuiltinLibraryIsAFewMinutesAtSeveralTempi) {
  const auto db = builtin_motion_db();
  double seconds = 0;
  for (const auto& c : db.clips) seconds += c.frames / c.fps;
  EXPECT_GE(seconds, 120.0);
  EXPECT_GE(db.clips.size(), 4u);
  EXPECT_GT(db.transitions.size(), 100u);
  // Each source keyframe that has any transition reaches other clips, not only its own.
  size_t cross = 0;
  for (const auto& t : db.transitions) cross += t.from_clip != t.to_clip;
  EXPECT_GT(cross, db.transitions.size() / 4);
}

// The shipped default library: real CMU salsa capture at its true 60 fps, with CMU's terms beside it,
// inside the 6 MiB the project allows, and a dancer's keyframe rate.
TEST(DefaultLibrary, IsRealCaptureWithItsLicenceWithinSixMiB) {
  const auto dir = default_library_dir();
  ASSERT_TRUE(dir) << "data/motions/cmu-salsa is missing";
  std::uintmax_t bytes = 0;
  int clips = 0;
  for (const auto& e : std::filesystem::directory_iterator(*dir)) {
    bytes += e.file_size();
    clips += e.path().string().ends_with(".bvh.gz");
  }
  EXPECT_LE(bytes, 6u << 20);
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(*dir) / "LICENSE_CMU.txt"));
  const MotionDatabase db = open_motion_library("");
  ASSERT_EQ(static_cast<int>(db.clips.size()), clips);
  EXPECT_GE(clips, 10);
  double seconds = 0;
  size_t keys = 0;
  for (const auto& c : db.clips) {
    EXPECT_DOUBLE_EQ(c.fps, 60.0) << c.name;
    EXPECT_TRUE(c.name.starts_with("60_") || c.name.starts_with("61_")) << c.name;
    seconds += c.frames / c.fps;
    keys += c.keyframes.size();
  }
  EXPECT_GT(seconds, 300.0);
  // Salsa stops about twice a second (one keyframe per beat at 100-130 bpm); the header's 120 fps would
  // halve the seconds and double the rate.
  EXPECT_GT(keys / seconds, 1.0);
  EXPECT_LT(keys / seconds, 3.5);
  EXPECT_GT(db.transitions.size(), 100u);
}

TEST(DefaultLibrary, GzipBvhReadsAsItsTextAndBadGzipIsAClearError) {
  const auto dir = test::temp_dir("bvh-gz");
  const auto clip = builtin_clips().front().clip;
  const std::string text = bvh_string(clip);
  const std::string gz = (dir / "one.bvh.gz").string();
  gzFile f = gzopen(gz.c_str(), "wb9");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(gzwrite(f, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
  gzclose(f);
  const MotionClip back = read_bvh_file(gz);
  EXPECT_EQ(back.name, "one");
  EXPECT_EQ(bvh_string(back), bvh_string(read_bvh(text, "one.bvh")));
  test::write_text(dir / "bad.bvh.gz", std::string("\x1f\x8b\x08") + "garbage that is not deflate at all");
  try {
    read_bvh_file((dir / "bad.bvh.gz").string());
    FAIL() << "a broken gzip file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.bvh.gz"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace d2m
