// BVH reading and writing: round trips, format variations, and every malformation a clear error.
#include <gtest/gtest.h>

#include <cmath>

#include "offline/formats/bvh_reader.hpp"
#include "offline/motion/procedural_dancer.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/core/error.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

const char* kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n"
    "\tJOINT Arm\n"
    "\t{\n"
    "\t\tOFFSET 1.5 0 0\n"
    "\t\tCHANNELS 3 Xrotation Zrotation Yrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 1 0 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0333333\n"
    "0 90 0 10 20 30 1 2 3\n"
    "1 91 0 11 21 31 1.5e1 -2 3E-2\n";

// Expects InputError whose message starts with "name:line:" and contains `what`.
void expect_error(const std::string& text, int line, const std::string& what) {
  try {
    read_bvh(text, "bad.bvh");
    FAIL() << "no error for: " << what;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("bad.bvh:" + std::to_string(line) + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(BvhReader, ReadsHierarchyChannelsAndMotion) {
  const MotionClip c = read_bvh(kSmall, "small.bvh");
  ASSERT_EQ(c.skeleton.joints.size(), 2u);
  EXPECT_EQ(c.skeleton.joints[1].name, "Arm");
  EXPECT_EQ(c.skeleton.joints[1].parent, 0);
  EXPECT_EQ(c.skeleton.channel_count, 9);
  EXPECT_EQ(c.skeleton.joints[0].channels[3], Channel::Yrotation);
  EXPECT_TRUE(c.skeleton.joints[1].has_end_site);
  EXPECT_EQ(c.frames, 2);
  EXPECT_NEAR(c.frame_time, 0.0333333, 1e-12);
  EXPECT_DOUBLE_EQ(c.frame(1)[6], 15.0);
  EXPECT_DOUBLE_EQ(c.frame(1)[8], 0.03);
}

// Root position channels: a whole position (CMU, Bandai: they repeat the OFFSET) or a displacement
// added to the OFFSET (Character Creator). Either way the dancer stands where the file means.
TEST(BvhReader, RootPositionChannelsThatAreDisplacementsFromTheOffsetAreTurnedIntoPositions) {
  auto file = [](const char* a, const char* b) {
    return std::string("HIERARCHY\nROOT Hip\n{\n OFFSET 0 100 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                       " End Site\n {\n  OFFSET 0 10 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n") + a + "\n" + b + "\n";
  };
  const MotionClip cc = read_bvh(file("1 -2 3 0 0 0", "2 -3 4 0 0 0"), "cc.bvh");
  EXPECT_DOUBLE_EQ(cc.pose(0).translation[0].y(), 98.0);
  EXPECT_DOUBLE_EQ(cc.pose(1).translation[0].x(), 2.0);
  const MotionClip whole = read_bvh(file("1 98 3 0 0 0", "2 97 4 0 0 0"), "whole.bvh");
  EXPECT_DOUBLE_EQ(whole.pose(0).translation[0].y(), 98.0);
  EXPECT_DOUBLE_EQ(whole.pose(1).translation[0].y(), 97.0);
}

TEST(BvhReader, AcceptsCrlfAndSpaces) {
  std::string crlf;
  for (char ch : std::string(kSmall)) {
    if (ch == '\n') crlf += "\r\n";
    else if (ch == '\t') crlf += "  ";
    else crlf += ch;
  }
  const MotionClip a = read_bvh(kSmall, "a.bvh");
  const MotionClip b = read_bvh(crlf, "b.bvh");
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.skeleton.signature(), b.skeleton.signature());
}

TEST(BvhWriter, RoundTripKeepsPrintPrecision) {
  const auto g = generate_dance_clip({.bpm = 120, .seconds = 4, .fps = 60, .seed = 3, .jitter_deg = 0.2});
  const std::string once = bvh_string(g.clip);
  const MotionClip back = read_bvh(once, "once.bvh");
  ASSERT_EQ(back.frames, g.clip.frames);
  ASSERT_EQ(back.skeleton.signature(), g.clip.skeleton.signature());
  for (size_t i = 0; i < back.values.size(); ++i) ASSERT_NEAR(back.values[i], g.clip.values[i], 5e-7) << i;
  EXPECT_EQ(bvh_string(back), once);  // a second pass changes nothing
}

TEST(BvhWriter, RoundTripPreservesJointsWithSixChannelsAndNoEndSite) {
  const MotionClip c = read_bvh(kSmall, "small.bvh");
  const MotionClip back = read_bvh(bvh_string(c), "again.bvh");
  EXPECT_EQ(back.skeleton.signature(), c.skeleton.signature());
  EXPECT_EQ(back.values, c.values);
  EXPECT_DOUBLE_EQ(back.skeleton.joints[1].end_site.x(), 1.0);
}

TEST(BvhReader, MalformedInputsAreClearErrors) {
  const std::string good = kSmall;
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  expect_error(good.substr(0, good.size() - 20), 20, "truncated MOTION");
  expect_error(replace("1 2 3\n", "1 2\n"), 19, "has 8 values");
  expect_error(replace("1 2 3\n", "1 2 3 4\n"), 19, "more values");
  expect_error(replace("20 30 1", "nan 30 1"), 19, "non-finite");
  expect_error(replace("20 30 1", "abc 30 1"), 19, "expected a number");
  expect_error(replace("Frame Time: 0.0333333", "Frame Time: 0"), 18, "Frame Time must be positive");
  expect_error(replace("Frame Time: 0.0333333", "Frame Time: -1"), 18, "Frame Time must be positive");
  expect_error(replace("\t\tEnd Site", "\t\tBONE X"), 10, "unknown keyword 'BONE'");
  expect_error(replace("CHANNELS 3 Xrotation", "CHANNELS 3 Wrotation"), 9, "unknown channel");
  expect_error(replace("CHANNELS 3", "CHANNELS 7"), 9, "channel count");
  expect_error(replace("Frames: 2", "Frames: 3"), 21, "truncated MOTION");
  expect_error(replace("Frames: 2", "Frames: 9"), 18, "bytes of values; the file has");
  expect_error(replace("Frame Time: 0.0333333", "Frame Time: 1e-11"), 18, "not motion capture");
  expect_error(replace("Frames: 2", "Frames: 1"), 20, "more frames");
  expect_error("", 1, "expected HIERARCHY");
  expect_error("HIERARCHY\nROOT A\n{\nOFFSET 0 0", 4, "unexpected end of file");
}

TEST(BvhReader, AbsurdSizesAreRefusedBeforeAllocating) {
  std::string deep = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
  for (int i = 0; i < 50; ++i) deep += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
  BvhLimits limits;
  limits.max_joints = 20;
  EXPECT_THROW(read_bvh(deep, "deep.bvh", limits), InputError);
  std::string huge = kSmall;
  huge.replace(huge.find("Frames: 2"), 9, "Frames: 900000000000");
  EXPECT_THROW(read_bvh(huge, "huge.bvh"), InputError);
  // Within the reader's value limit, but far beyond what the file's bytes can hold: refused at once.
  std::string many = kSmall;
  many.replace(many.find("Frames: 2"), 9, "Frames: 44444444");
  try {
    read_bvh(many, "many.bvh");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes of values"), std::string::npos) << e.what();
  }
}

// Well-formed to the end (closed braces, a MOTION section), so only the joint limit can refuse it: from a
// string by the parser, from a file already while it is read (the joints counted as the hierarchy arrives).
TEST(BvhReader, TooManyJointsIsRefusedByTheLimitWithItsLine) {
  const int n = 5000;
  std::string deep = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int i = 1; i < n; ++i) deep += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  deep += "End Site\n{\nOFFSET 0 1 0\n}\n";
  for (int i = 0; i < n; ++i) deep += "}\n";
  deep += "MOTION\nFrames: 1\nFrame Time: 0.01\n";
  for (int i = 0; i < 3 * n; ++i) deep += "0 ";
  deep += "\n";
  const std::string line = ":" + std::to_string(2 + 4 * 4096) + ": more than 4096 joints";  // the 4097th joint's line
  try {
    read_bvh(deep, "deep.bvh");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 4096 joints"), std::string::npos) << e.what();
  }
  const auto dir = test::temp_dir("bvh-deep");
  test::write_text(dir / "deep.bvh", deep);
  try {
    read_bvh_file((dir / "deep.bvh").string());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("deep.bvh" + line), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(BvhWriter, FileWriteIsAtomic) {
  const auto dir = test::temp_dir("bvh-atomic");
  const MotionClip c = read_bvh(kSmall, "small.bvh");
  write_bvh_file((dir / "out.bvh").string(), c);
  EXPECT_EQ(read_bvh_file((dir / "out.bvh").string()).values, c.values);
  EXPECT_THROW(write_bvh_file((dir / "missing" / "out.bvh").string(), c), InputError);
  int files = 0;
  for ([[maybe_unused]] auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);  // no temporary left behind
}

}  // namespace
}  // namespace d2m
