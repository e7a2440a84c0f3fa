// Onsets and offline beats on generated music with known beats, and bad audio files.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "offline/beat_tracker.hpp"
#include "rt/audio_file.hpp"
#include "rt/error.hpp"
#include "synth_audio.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

// A click track with a chord pad: a short decaying 880 Hz + 220 Hz burst on every beat.
std::vector<float> clicks(double bpm, double seconds, double first_beat, int rate = 22050) {
  std::vector<float> s(static_cast<size_t>(seconds * rate), 0.0f);
  for (size_t i = 0; i < s.size(); ++i)
    s[i] = 0.02f * static_cast<float>(std::sin(2 * std::numbers::pi * 261.6 * i / rate));  // quiet held C4
  for (double t = first_beat; t < seconds; t += 60.0 / bpm) {
    const auto start = static_cast<size_t>(t * rate);
    for (size_t i = 0; i < static_cast<size_t>(0.08 * rate) && start + i < s.size(); ++i) {
      const double e = std::exp(-static_cast<double>(i) / (0.015 * rate));
      s[start + i] += static_cast<float>(0.5 * e * (std::sin(2 * std::numbers::pi * 880 * i / rate) + std::sin(2 * std::numbers::pi * 220 * i / rate)));
    }
  }
  return s;
}

TEST(Onsets, PeakAtEachClick) {
  const auto s = clicks(120, 6, 0.5);
  const auto oc = onset_curve_of_samples(s);
  // The strongest onset frame near each click lies within 25 ms of it.
  for (double t = 0.5; t < 5.5; t += 0.5) {
    int best = -1;
    for (int i = 0; i < static_cast<int>(oc.d.size()); ++i) {
      const double ti = oc.time_offset + i / oc.frame_rate;
      if (std::abs(ti - t) < 0.15 && (best < 0 || oc.d[static_cast<size_t>(i)] > oc.d[static_cast<size_t>(best)])) best = i;
    }
    ASSERT_GE(best, 0);
    EXPECT_NEAR(oc.time_offset + best / oc.frame_rate, t, 0.025) << "click at " << t;
  }
}

class ClickTempo : public ::testing::TestWithParam<double> {};

TEST_P(ClickTempo, BeatsOnTheClicks) {
  const double bpm = GetParam();
  const double first = 0.37;
  const auto r = track_beats(onset_curve_of_samples(clicks(bpm, 20, first)));
  ASSERT_FALSE(r.silent);
  EXPECT_NEAR(r.tempo_bpm, bpm, bpm * 0.04);
  // Every click after the first two seconds has a beat within 40 ms, and no beat is off a click.
  const double period = 60.0 / bpm;
  int hits = 0, clicks_n = 0;
  for (double t = first; t < 19.5; t += period) {
    if (t < 2.0) continue;
    ++clicks_n;
    for (double b : r.beats)
      if (std::abs(b - t) < 0.04) {
        ++hits;
        break;
      }
  }
  EXPECT_GE(hits, clicks_n - 1);
  for (double b : r.beats) {
    if (b < 2.0 || b > 19.5) continue;
    const double phase = std::fmod(b - first + 10 * period, period);
    EXPECT_LT(std::min(phase, period - phase), 0.04) << "beat at " << b;
  }
}

INSTANTIATE_TEST_SUITE_P(Tempi, ClickTempo, ::testing::Values(72.0, 100.0, 128.0, 150.0));

// Swung accompaniment whose loud off-beats draw the tracker: the swing check must put the beats back on
// the beats (and without it they stay off, so the check is what is being tested).
TEST(Beats, SwungOffBeatsAreNotTakenForTheBeat) {
  const double bpm = 150, first = 0.5, seconds = 20;
  const OnsetCurve oc = onset_curve_of_samples(test::swung_off_beats(bpm, seconds, first, 22050));
  const BeatResult r = track_beats(oc);
  EXPECT_NEAR(r.tempo_bpm, bpm, bpm * 0.04);
  EXPECT_GT(test::share_on_grid(r.beats, first, 60 / bpm, 3.0, seconds - 1), 0.9);
  BeatTrackerParams no_check;
  no_check.swing_ratio = 0;
  EXPECT_LT(test::share_on_grid(track_beats(oc, no_check).beats, first, 60 / bpm, 3.0, seconds - 1), 0.1);
}

// Off-beat chords over a kick on the beat: the chords draw the tracker; the low band's check must put the
// beats back on the kick (and without it they stay on the chords).
TEST(Beats, OffBeatAccentsOverAKickAreNotTakenForTheBeat) {
  const double bpm = 120, first = 0.5, seconds = 20;
  const OnsetCurve oc = onset_curve_of_samples(test::kick_and_off_beat_chords(bpm, seconds, first, 22050));
  EXPECT_GT(test::share_on_grid(track_beats(oc).beats, first, 60 / bpm, 3.0, seconds - 1), 0.9);
  BeatTrackerParams no_check;
  no_check.low_ratio = 0;
  EXPECT_LT(test::share_on_grid(track_beats(oc, no_check).beats, first, 60 / bpm, 3.0, seconds - 1), 0.1);
}

// The phase checks on no evidence at all (a band that is silent throughout): nothing moves.
TEST(Beats, PhaseChecksLeaveBeatsAloneWithoutEvidence) {
  std::vector<int> beats;
  for (int f = 10; f < 2000; f += 40) beats.push_back(f);
  const std::vector<double> silent(2100, 0.0);
  std::vector<int> b = beats;
  swing_phase_check(b, silent, 2.0);
  EXPECT_EQ(b, beats);
  low_phase_check(b, silent, 1.5);
  EXPECT_EQ(b, beats);
  // And with evidence only halfway between the beats, the low-band check does move them there.
  std::vector<double> between(2100, 0.0);
  for (int f : beats) between[static_cast<size_t>(f + 20)] = 1.0;
  low_phase_check(b, between, 1.5);
  EXPECT_EQ(b[3], beats[3] + 20);
}

TEST(Beats, SilenceHasNoBeats) {
  const auto r = track_beats(onset_curve_of_samples(std::vector<float>(22050 * 5, 0.0f)));
  EXPECT_TRUE(r.silent);
  EXPECT_TRUE(r.beats.empty());
}

TEST(AudioFile, BadFilesAreClearErrors) {
  const auto dir = test::temp_dir("audio");
  test::write_text(dir / "empty.wav", "");
  test::write_text(dir / "text.wav", "this is not a wav file, it is text of some length...");
  std::vector<float> tone(8000);
  for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.3f * static_cast<float>(std::sin(0.05 * static_cast<double>(i)));
  write_wav_mono((dir / "ok.wav").string(), tone, 16000);
  const std::string ok = test::read_text(dir / "ok.wav");
  test::write_text(dir / "header.wav", ok.substr(0, 30));
  for (const char* f : {"empty.wav", "text.wav", "header.wav", "missing.wav"})
    EXPECT_THROW(AudioFileReader((dir / f).string(), 22050), InputError) << f;
  // A good file resamples to the analysis rate.
  const auto back = read_audio_mono((dir / "ok.wav").string(), 22050);
  EXPECT_NEAR(static_cast<double>(back.size()), 8000 * 22050.0 / 16000, 64);
  const auto r = test::run_d2m("beats " + (dir / "text.wav").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("text.wav"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace d2m
