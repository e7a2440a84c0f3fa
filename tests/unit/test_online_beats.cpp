// The live tracker: causal beats on a click track, committed before they happen, and the event queue.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rt/event_queue.hpp"
#include "rt/online_beat_tracker.hpp"
#include "synth_audio.hpp"

namespace d2m {
namespace {

std::vector<float> click_track(double bpm, double seconds, double first, int rate = 44100) {
  std::vector<float> s(static_cast<size_t>(seconds * rate), 0.0f);
  for (double t = first; t < seconds; t += 60.0 / bpm) {
    const auto a = static_cast<size_t>(t * rate);
    for (size_t i = 0; i < static_cast<size_t>(0.06 * rate) && a + i < s.size(); ++i)
      s[a + i] += static_cast<float>(0.5 * std::exp(-static_cast<double>(i) / (0.012 * rate)) *
                                     (std::sin(2 * std::numbers::pi * 880 * i / rate) + std::sin(2 * std::numbers::pi * 110 * i / rate)));
  }
  return s;
}

class OnlineClicks : public ::testing::TestWithParam<double> {};

TEST_P(OnlineClicks, LocksWithinThreeSecondsAndCommitsAhead) {
  const double bpm = GetParam(), first = 0.3, period = 60.0 / bpm;
  const auto s = click_track(bpm, 20, first);
  OnlineBeatTracker tr;
  MusicEvent e;
  std::vector<double> beats;
  for (size_t i = 0; i + 512 <= s.size(); i += 512) {
    if (!tr.process(&s[i], &e)) continue;
    const double emitted = static_cast<double>(e.frame) / 44100.0;
    EXPECT_GE(e.time_s, emitted - 1e-9) << "a beat committed after it happened";
    beats.push_back(e.time_s);
  }
  EXPECT_NEAR(tr.bpm(), bpm, bpm * 0.03);
  // After 3 s every beat is within 40 ms of a click, and every click has one.
  int on = 0, total = 0;
  for (double b : beats) {
    if (b < 3.0) continue;
    ++total;
    const double ph = std::fmod(b - first + 100 * period, period);
    on += std::min(ph, period - ph) < 0.04;
  }
  EXPECT_GE(on, total - 1);
  EXPECT_GE(total, static_cast<int>((20 - 3.5) / period) - 1);
}

INSTANTIATE_TEST_SUITE_P(Tempi, OnlineClicks, ::testing::Values(90.0, 120.0, 140.0));

// Beats the live tracker commits after `from` seconds of a signal at 44.1 kHz.
std::vector<double> online_beats(const std::vector<float>& s, const OnlineBeatConfig& cfg, double from) {
  OnlineBeatTracker tr(cfg);
  MusicEvent e;
  std::vector<double> beats;
  for (size_t i = 0; i + 512 <= s.size(); i += 512)
    if (tr.process(&s[i], &e) && e.time_s >= from) beats.push_back(e.time_s);
  return beats;
}

// Digital silence, and silence before the music: no beat before there is an onset to follow.
TEST(OnlineBeats, NoBeatInSilence) {
  EXPECT_TRUE(online_beats(std::vector<float>(10 * 44100, 0.0f), {}, 0.0).empty());
  std::vector<float> s(6 * 44100, 0.0f);
  const auto clicks = click_track(120, 12, 0.3);
  s.insert(s.end(), clicks.begin(), clicks.end());
  const auto beats = online_beats(s, {}, 0.0);
  ASSERT_FALSE(beats.empty());
  EXPECT_GE(beats.front(), 6.3 - 0.05) << "the first beat is a click's, not one guessed in the silence";
}

// Swung accompaniment with the off-beat louder than the beat, and off-beat chords over a kick on the beat
// (see the offline tests of the same names): after the first seconds the live tracker's beats are on the
// beats, and without its swing or low-band check they are not.
TEST(OnlineBeats, SwungOffBeatsAreNotTakenForTheBeat) {
  const double bpm = 150, first = 0.3, seconds = 24;
  const auto s = test::swung_off_beats(bpm, seconds, first, 44100);
  EXPECT_GT(test::share_on_grid(online_beats(s, {}, 10.0), first, 60 / bpm, 10.0, seconds), 0.9);
  OnlineBeatConfig no_check;
  no_check.swing_ratio = 0;
  EXPECT_LT(test::share_on_grid(online_beats(s, no_check, 10.0), first, 60 / bpm, 10.0, seconds), 0.1);
}

TEST(OnlineBeats, OffBeatAccentsOverAKickAreNotTakenForTheBeat) {
  const double bpm = 120, first = 0.3, seconds = 24;
  const auto s = test::kick_and_off_beat_chords(bpm, seconds, first, 44100);
  EXPECT_GT(test::share_on_grid(online_beats(s, {}, 10.0), first, 60 / bpm, 10.0, seconds), 0.9);
  OnlineBeatConfig no_check;
  no_check.low_ratio = 0;
  EXPECT_LT(test::share_on_grid(online_beats(s, no_check, 10.0), first, 60 / bpm, 10.0, seconds), 0.1);
}

TEST(EventQueue, FullQueueDropsAndCounts) {
  EventQueue<8> q;
  MusicEvent e;
  int pushed = 0;
  for (int i = 0; i < 20; ++i) pushed += q.push(e);
  EXPECT_LT(pushed, 20);
  EXPECT_EQ(q.dropped(), static_cast<std::uint64_t>(20 - pushed));
  int popped = 0;
  while (q.pop(e)) ++popped;
  EXPECT_EQ(popped, pushed);
}

}  // namespace
}  // namespace d2m
