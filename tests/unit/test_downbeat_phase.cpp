// The bar lines from beat-synchronous evidence (offline/music/downbeat_phase): the bass spectrum's change
// across each beat, and the network's downbeat probability, each on its own and together.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "offline/music/downbeat_phase.hpp"

namespace d2m {
namespace {

constexpr int kBassRate = 44100;

// Every beat the same click; a bass note held through each bar, a different one from bar to bar. The
// first bar line falls on beat `first_bar_beat`, so the phase to find is that.
std::vector<float> bass_moving_on_the_bar(double bpm, int meter, int first_bar_beat, double seconds, std::vector<double>* beats) {
  std::vector<float> s(static_cast<size_t>(seconds * kBassRate), 0.0f);
  const double period = 60.0 / bpm;
  const double notes[5] = {55.0, 73.4, 65.4, 82.4, 49.0};  // A1 D2 C2 E2 G1
  int beat = 0;
  for (double t = 0.2; t + period < seconds; t += period, ++beat) {
    beats->push_back(t);
    const auto a = static_cast<size_t>(t * kBassRate);
    for (size_t i = 0; i < 200 && a + i < s.size(); ++i) s[a + i] += static_cast<float>(0.5 * std::exp(-static_cast<double>(i) / 40.0) * (static_cast<int>((i * 7919) % 13) - 6) / 6.0);
    const int bar = (beat - first_bar_beat + 4 * meter) / meter;  // bars before the first one count too
    const double f = notes[bar % 5];
    for (size_t i = 0; i < static_cast<size_t>(period * kBassRate) && a + i < s.size(); ++i)
      s[a + i] += static_cast<float>(0.3 * std::sin(2 * std::numbers::pi * f * static_cast<double>(a + i) / kBassRate));
  }
  return s;
}

TEST(DownbeatPhase, TheBassMovingOnTheBarLineFindsIt) {
  for (int meter : {3, 4}) {
    for (int first = 0; first < meter; ++first) {
      std::vector<double> beats;
      const FluxFeatures f = flux_features_of_samples(bass_moving_on_the_bar(110, meter, first, 30, &beats));
      ASSERT_FALSE(f.decimated.empty());
      const std::vector<double> change = spectral_change_at(f, beats);
      ASSERT_EQ(change.size(), beats.size());
      // No downbeat probability to go by: the spectrum alone says where the bars begin.
      const std::vector<double> flat(beats.size(), 0.1);
      EXPECT_EQ(downbeat_phase(flat, change, meter), first) << "meter " << meter;
    }
  }
}

TEST(DownbeatPhase, TheNetworkAloneDecidesOverAStillSpectrum) {
  std::vector<double> net(64, 0.05), still(64, 0.2);
  for (size_t i = 2; i < net.size(); i += 4) net[i] = 0.3;
  EXPECT_EQ(downbeat_phase(net, still, 4), 2);
  // Fewer than two bars: nothing to say.
  EXPECT_EQ(downbeat_phase(std::vector<double>(7, 0.1), std::vector<double>(7, 0.1), 4), -1);
}

TEST(DownbeatPhase, BeatsAreRelabelledAndKept) {
  BarBeats b;
  for (int i = 0; i < 16; ++i) b.beats.push_back(0.5 * i), b.beat_in_bar.push_back(i % 4 + 1);
  b.meter = 4;
  std::vector<double> net(16, 0.0), change(16, 0.0);
  for (size_t i = 1; i < 16; i += 4) net[i] = 1.0, change[i] = 1.0;
  const BarBeats r = with_downbeat_phase(b, net, change);
  EXPECT_EQ(r.beats, b.beats);
  EXPECT_EQ(r.meter, 4);
  ASSERT_EQ(r.downbeats.size(), 4u);
  EXPECT_DOUBLE_EQ(r.downbeats[0], 0.5);
  EXPECT_EQ(r.beat_in_bar[0], 4);
  EXPECT_EQ(r.beat_in_bar[1], 1);
  // Silence has no bars to move.
  BarBeats silent;
  silent.silent = true;
  EXPECT_TRUE(with_downbeat_phase(silent, {}, {}).downbeats.empty());
}

}  // namespace
}  // namespace d2m
