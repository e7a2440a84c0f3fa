// Pieces of the stage outputs that need no network: the Unity humanoid names guessed for the skeletons
// we meet, and the live energy sections.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <map>
#include <thread>
#include <unistd.h>

#include "rt/live/energy_sections.hpp"
#include "rt/motion/humanoid_map.hpp"

#include "rt/output/disk_writer.hpp"
#include "rt/output/event_log.hpp"

namespace d2m {
namespace {

// A chain-free skeleton is enough for name mapping: joint 0 is the root, the rest its children.
Skeleton named(const std::vector<std::string>& names) {
  Skeleton s;
  for (size_t i = 0; i < names.size(); ++i) {
    Joint j;
    j.name = names[i];
    j.parent = i == 0 ? -1 : 0;
    s.joints.push_back(j);
  }
  s.index_channels();
  return s;
}

std::map<std::string, std::string> mapping(const std::vector<std::string>& names) {
  const auto m = unity_humanoid_names(named(names));
  std::map<std::string, std::string> out;
  for (size_t i = 0; i < names.size(); ++i) out[names[i]] = m[i];
  return out;
}

TEST(HumanoidMap, CmuSalsaNames) {
  const auto m = mapping({"hip", "abdomen", "chest", "neck", "head", "leftEye", "rCollar", "rShldr", "rForeArm", "rHand", "rThumb1",
                          "lCollar", "lShldr", "lForeArm", "lHand", "rButtock", "rThigh", "rShin", "rFoot", "lThigh", "lShin", "lFoot"});
  EXPECT_EQ(m.at("hip"), "Hips");
  EXPECT_EQ(m.at("abdomen"), "Spine");
  EXPECT_EQ(m.at("chest"), "Chest");
  EXPECT_EQ(m.at("head"), "Head");
  EXPECT_EQ(m.at("rCollar"), "RightShoulder");
  EXPECT_EQ(m.at("rShldr"), "RightUpperArm");
  EXPECT_EQ(m.at("lForeArm"), "LeftLowerArm");
  EXPECT_EQ(m.at("lHand"), "LeftHand");
  EXPECT_EQ(m.at("rThigh"), "RightUpperLeg");
  EXPECT_EQ(m.at("lShin"), "LeftLowerLeg");
  EXPECT_EQ(m.at("rFoot"), "RightFoot");
  EXPECT_EQ(m.at("rThumb1"), "");
  EXPECT_EQ(m.at("leftEye"), "");
  EXPECT_EQ(m.at("rButtock"), "");
}

TEST(HumanoidMap, CmuClassicBandaiAndCharacterCreatorNames) {
  const auto cmu = mapping({"Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "LowerBack", "Spine", "Spine1", "Neck",
                            "Neck1", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "RightArm"});
  EXPECT_EQ(cmu.at("LHipJoint"), "");
  EXPECT_EQ(cmu.at("LeftUpLeg"), "LeftUpperLeg");
  EXPECT_EQ(cmu.at("LeftLeg"), "LeftLowerLeg");
  EXPECT_EQ(cmu.at("LeftToeBase"), "LeftToes");
  EXPECT_EQ(cmu.at("LowerBack"), "Spine");
  EXPECT_EQ(cmu.at("Spine"), "Chest");
  EXPECT_EQ(cmu.at("Spine1"), "UpperChest");
  EXPECT_EQ(cmu.at("Neck"), "Neck");
  EXPECT_EQ(cmu.at("Neck1"), "");
  EXPECT_EQ(cmu.at("LeftShoulder"), "LeftShoulder");
  EXPECT_EQ(cmu.at("LeftArm"), "LeftUpperArm");
  EXPECT_EQ(cmu.at("RightArm"), "RightUpperArm");
  const auto bandai = mapping({"Hips", "Spine", "Chest", "Neck", "Head", "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L", "UpperLeg_R",
                               "LowerLeg_R", "Foot_R", "Toes_R"});
  EXPECT_EQ(bandai.at("Shoulder_L"), "LeftShoulder");
  EXPECT_EQ(bandai.at("UpperArm_L"), "LeftUpperArm");
  EXPECT_EQ(bandai.at("LowerArm_L"), "LeftLowerArm");
  EXPECT_EQ(bandai.at("Chest"), "Chest");
  EXPECT_EQ(bandai.at("Toes_R"), "RightToes");
  const auto cc = mapping({"CC_Base_Pelvis", "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_CalfTwist01", "CC_Base_L_Foot", "CC_Base_Waist",
                           "CC_Base_Spine01", "CC_Base_Spine02", "CC_Base_Head", "CC_Base_R_Clavicle", "CC_Base_R_Upperarm",
                           "CC_Base_R_Forearm", "CC_Base_R_Hand", "CC_Base_R_Index1"});
  EXPECT_EQ(cc.at("CC_Base_Pelvis"), "Hips");
  EXPECT_EQ(cc.at("CC_Base_L_Thigh"), "LeftUpperLeg");
  EXPECT_EQ(cc.at("CC_Base_L_Calf"), "LeftLowerLeg");
  EXPECT_EQ(cc.at("CC_Base_L_CalfTwist01"), "");
  EXPECT_EQ(cc.at("CC_Base_Waist"), "Spine");
  EXPECT_EQ(cc.at("CC_Base_Spine01"), "Chest");
  EXPECT_EQ(cc.at("CC_Base_R_Clavicle"), "RightShoulder");
  EXPECT_EQ(cc.at("CC_Base_R_Upperarm"), "RightUpperArm");
  EXPECT_EQ(cc.at("CC_Base_R_Index1"), "");
}

// Clip names reach the --events log as JSON strings: quotes, backslashes and newlines escaped.
TEST(EventLog, NamesAreEscaped) {
  EXPECT_EQ(json_string("plain"), "\"plain\"");
  EXPECT_EQ(json_string("a\"b\\c\nd\te"), "\"a\\\"b\\\\c\\u000ad\\u0009e\"");
  const nlohmann::json parsed = nlohmann::json::parse(json_string("x\"\n\x01y"));
  EXPECT_EQ(parsed.get<std::string>(), "x\"\n\x01y");
}

// A disk that stops (a pipe nobody reads): the producer is never held up, every line is either written
// or counted as dropped, and once the disk moves again everything queued is written.
TEST(DiskWriter, AStalledDiskNeverBlocksTheProducerAndDropsAreCounted) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::FILE* out = ::fdopen(fds[1], "w");
  ASSERT_NE(out, nullptr);
  std::setvbuf(out, nullptr, _IONBF, 0);
  DiskWriter w(out);
  const std::string line(99, 'x');
  const int n = 20000;  // 2 MB: far more than the pipe (64 KB) and the queue hold
  const auto t0 = std::chrono::steady_clock::now();
  int accepted = 0;
  for (int i = 0; i < n; ++i) accepted += w.write(line + "\n");
  const double push_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(push_s, 0.5) << "the producer waited for the disk";
  EXPECT_GT(w.dropped(), 0u);
  EXPECT_EQ(static_cast<std::uint64_t>(n - accepted), w.dropped());
  // The disk moves again: a reader empties the pipe; drain() writes everything that was queued.
  std::size_t bytes = 0;
  std::thread reader([&] {
    char buf[65536];
    for (ssize_t r; (r = ::read(fds[0], buf, sizeof buf)) > 0;) bytes += static_cast<std::size_t>(r);
  });
  w.drain();
  std::fclose(out);
  reader.join();
  ::close(fds[0]);
  EXPECT_FALSE(w.failed());
  EXPECT_EQ(w.written() + w.dropped(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(bytes, w.written() * 100);
}

TEST(EnergySections, QuietLoudQuietIsABA) {
  EnergySections s;
  std::string labels = "A";
  auto feed = [&](double from, double to, double db) {
    for (double t = from; t < to; t += 0.1)
      if (s.push(t, db)) labels += s.label();
  };
  feed(0, 20, -40);
  feed(20, 40, -25);  // 15 dB louder
  feed(40, 60, -40);
  feed(60, 80, -12);  // louder still: a third section
  EXPECT_EQ(labels, "ABAC");
}

TEST(EnergySections, SmallSwingsAreNoSection) {
  EnergySections s;
  int changes = 0;
  for (double t = 0; t < 60; t += 0.1) changes += s.push(t, -30 + 3 * std::sin(t));
  EXPECT_EQ(changes, 0);
}

}  // namespace
}  // namespace d2m
