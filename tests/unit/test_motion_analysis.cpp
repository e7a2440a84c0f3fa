// Weight Effort, keyframes and intensity on the procedural dancer, whose stop poses are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "offline/motion/joint_weights.hpp"
#include "offline/motion/motion_analysis.hpp"
#include "offline/motion/procedural_dancer.hpp"

namespace d2m {
namespace {

// Every known stop has a detected keyframe within +-1 frame, and every keyframe is a known stop.
void expect_keyframes_match(const GeneratedClip& g, const MotionAnalysis& a) {
  size_t matched = 0;
  for (int stop : g.stop_frames) {
    const bool hit = std::any_of(a.keyframes.begin(), a.keyframes.end(), [&](int k) { return std::abs(k - stop) <= 1; });
    EXPECT_TRUE(hit) << "stop at frame " << stop << " not detected";
    matched += hit;
  }
  for (int k : a.keyframes) {
    const bool known = std::any_of(g.stop_frames.begin(), g.stop_frames.end(), [&](int s) { return std::abs(k - s) <= 1; });
    EXPECT_TRUE(known) << "keyframe at frame " << k << " is no stop pose";
  }
  EXPECT_EQ(matched, g.stop_frames.size());
}

class KnownStops : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(KnownStops, KeyframesWithinOneFrame) {
  const auto [bpm, fps, jitter] = GetParam();
  const auto g = generate_dance_clip({.bpm = bpm, .seconds = 20, .fps = fps, .seed = 5, .jitter_deg = jitter});
  ASSERT_GT(g.stop_frames.size(), 10u);
  expect_keyframes_match(g, analyze_motion(g.clip, fps));
}

INSTANTIATE_TEST_SUITE_P(TempiRatesNoise, KnownStops,
                         ::testing::Values(std::make_tuple(90.0, 60.0, 0.0), std::make_tuple(120.0, 60.0, 0.05),
                                           std::make_tuple(140.0, 120.0, 0.0), std::make_tuple(100.0, 30.0, 0.0),
                                           std::make_tuple(128.0, 100.0, 0.0)));

TEST(MotionAnalysis, IntensityFollowsEnergyAndSpeed) {
  // Same moves, twice the tempo: twice the angular speed, so about twice the intensity.
  const auto slow = generate_dance_clip({.bpm = 70, .seconds = 20, .fps = 60, .seed = 9});
  const auto fast = generate_dance_clip({.bpm = 140, .seconds = 10, .fps = 60, .seed = 9});
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const auto a = analyze_motion(slow.clip, 60), b = analyze_motion(fast.clip, 60);
  EXPECT_NEAR(mean(b.intensity) / mean(a.intensity), 2.0, 0.25);
  ASSERT_EQ(a.intensity.size() + 1, a.keyframes.size());
}

TEST(MotionAnalysis, FindMinimaHonoursSeparationAndProminence) {
  std::vector<double> w(200, 10.0);
  for (int i = 0; i < 200; ++i) w[i] = 10.0 + 5.0 * std::cos(2 * 3.14159265358979 * i / 20.0);  // minima at 10, 30, ...
  w[52] -= 0.5;  // a ripple on a slope: shallow
  auto m = find_minima(w, 5, 1.0);
  ASSERT_EQ(m.size(), 10u);
  for (size_t i = 0; i < m.size(); ++i) EXPECT_EQ(m[i], 10 + 20 * static_cast<int>(i));
  EXPECT_EQ(find_minima(w, 25, 1.0).size(), 5u);  // separation 25 keeps every other minimum at most
  EXPECT_TRUE(find_minima(w, 5, 20.0).empty());
  EXPECT_TRUE(find_minima(std::vector<double>(50, 3.0), 5, 0.0).empty());  // flat: no stops
}

TEST(JointWeights, FingersFaceAndDeadJointsDropOut) {
  Skeleton s;
  for (const char* n : {"hip", "abdomen", "rThumb1", "leftEye", "CC_Base_L_UpperarmTwist01", "rShldr", "rHand", "rMid1"}) {
    Joint j;
    j.name = n;
    j.parent = s.joints.empty() ? -1 : 0;
    j.channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
    s.joints.push_back(j);
  }
  s.index_channels();
  EXPECT_EQ(body_part_weight(s, 2), 0.0);
  EXPECT_EQ(body_part_weight(s, 3), 0.0);
  EXPECT_EQ(body_part_weight(s, 4), 0.0);
  EXPECT_EQ(body_part_weight(s, 5), 1.0);
  EXPECT_EQ(body_part_weight(s, 6), 0.5);
  EXPECT_EQ(body_part_weight(s, 7), 0.0);
  // All joints move except the abdomen: it drops out by measurement.
  const int frames = 10;
  std::vector<float> speeds(frames * s.joints.size(), 1.0f);
  for (int f = 0; f < frames; ++f) speeds[f * s.joints.size() + 1] = 0.0f;
  const auto w = joint_weights(s, speeds, frames);
  EXPECT_EQ(w[1], 0.0);
  EXPECT_EQ(w[5], 1.0);
}

}  // namespace
}  // namespace d2m
