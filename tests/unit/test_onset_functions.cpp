// The complex spectral difference and the half-band decimator that feeds the constant-Q transform.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "rt/beat/band_flux.hpp"
#include "rt/dsp/halfband.hpp"

namespace d2m {
namespace {

double tone_gain(double hz, double rate) {
  HalfbandDecimator h;
  const size_t n = 8192;
  std::vector<float> in(n), out(n / 2);
  for (size_t i = 0; i < n; ++i) in[i] = static_cast<float>(std::sin(2 * std::numbers::pi * hz * static_cast<double>(i) / rate));
  h.process(in.data(), n, out.data());
  double e = 0;
  for (size_t i = 1024; i < out.size(); ++i) e += static_cast<double>(out[i]) * out[i];
  return std::sqrt(2 * e / static_cast<double>(out.size() - 1024));
}

TEST(Halfband, PassesTheLowerHalfAndStopsTheUpper) {
  EXPECT_NEAR(tone_gain(1000, 44100), 1.0, 0.01);
  EXPECT_NEAR(tone_gain(8000, 44100), 1.0, 0.02);
  EXPECT_LT(20 * std::log10(tone_gain(16000, 44100)), -40.0) << "16 kHz would alias to 6 kHz";
  EXPECT_LT(20 * std::log10(tone_gain(20000, 44100)), -40.0);
}

// The filter sums many outputs at once; fed two samples at a time it makes one output per call, one at a
// time. Both must give the same numbers to the bit, whatever the split of the input.
TEST(Halfband, SameOutputsToTheBitHoweverTheInputIsSplit) {
  const size_t n = 4096;
  std::vector<float> in(n);
  for (size_t i = 0; i < n; ++i) in[i] = static_cast<float>(std::sin(0.37 * static_cast<double>(i)) + 0.3 * std::cos(0.011 * static_cast<double>(i * i % 977)));
  HalfbandDecimator whole, pairs, uneven;
  std::vector<float> a(n / 2), b(n / 2), c(n / 2);
  whole.process(in.data(), n, a.data());
  for (size_t i = 0; i < n; i += 2) pairs.process(&in[i], 2, &b[i / 2]);
  for (size_t i = 0, k = 6; i < n; i += k, k = k % 90 + 38) {
    const size_t m = std::min(k, n - i);
    uneven.process(&in[i], m, &c[i / 2]);
  }
  for (size_t j = 0; j < n / 2; ++j) {
    ASSERT_EQ(a[j], b[j]) << "output " << j;
    ASSERT_EQ(a[j], c[j]) << "output " << j;
  }
  EXPECT_GT(*std::max_element(a.begin(), a.end()), 0.5f);
}

// The beat tracker's features: a bass thump moves the low region, a bright burst the high one, a steady
// tone moves neither, and a chord change moves the harmonic change; each at the right time.
TEST(BandFlux, EachFeatureAnswersItsOwnEvent) {
  const double rate = 44100;
  const int hop = 512;
  std::vector<float> s(static_cast<size_t>(6 * rate), 0.0f);
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double f = t < 4.0 ? 440.0 : 587.3;  // a held tone that changes pitch at 4.0 s
    s[i] = static_cast<float>(0.2 * std::sin(2 * std::numbers::pi * f * t));
  }
  auto burst = [&](double at, double hz) {
    const auto a0 = static_cast<size_t>(at * rate);
    // A 5 ms attack: a sine that starts at full amplitude clicks across the whole spectrum.
    for (size_t i = 0; i < 6000; ++i)
      s[a0 + i] += static_cast<float>(0.6 * std::min(1.0, static_cast<double>(i) / 220.0) * std::exp(-static_cast<double>(i) / 1500.0) *
                                      std::sin(2 * std::numbers::pi * hz * static_cast<double>(i) / rate));
  };
  burst(2.0, 60.0);    // low
  burst(3.0, 5000.0);  // high
  BandFlux flux;
  std::vector<FluxFrame> v;
  for (size_t i = 0; i + hop <= s.size(); i += hop) v.push_back(flux.process(&s[i]));
  auto time_of = [&](size_t k) { return (static_cast<double>(k + 1) * hop - flux.latency_samples()) / rate; };
  auto peak = [&](int feature, double from, double to) {
    size_t best = 0;
    float val = -1;
    for (size_t k = 0; k < v.size(); ++k)
      if (time_of(k) >= from && time_of(k) < to && v[k][static_cast<size_t>(feature)] > val) val = v[k][static_cast<size_t>(feature)], best = k;
    return std::pair<double, float>(time_of(best), val);
  };
  EXPECT_NEAR(peak(0, 1.5, 2.5).first, 2.0, 0.03);
  EXPECT_NEAR(peak(1, 2.5, 3.5).first, 3.0, 0.03);
  // The harmonic change peaks after the change, by the time its recent window (0.2 s) holds only the
  // new pitch.
  EXPECT_GT(peak(2, 3.5, 4.7).first, 4.0 - 0.03);
  EXPECT_LT(peak(2, 3.5, 4.7).first, 4.0 + BandFluxConfig{}.chroma_recent_s + 0.05);
  // The steady tone between 1.0 and 1.8 s: next to nothing in any feature, against each event.
  for (int f = 0; f < 3; ++f) {
    const float steady = peak(f, 1.0, 1.8).second;
    const float event = f == 0 ? peak(0, 1.5, 2.5).second : f == 1 ? peak(1, 2.5, 3.5).second : peak(2, 3.5, 4.7).second;
    EXPECT_LT(steady, 0.25f * event) << "feature " << f;
  }
  // The thump is low, the burst high: the low region's share of the response is larger for the thump.
  // (Each region is divided by its own running mean, and log(1 + |X|) counts the faint spectral leakage
  // of a loud note, so a region hears the other's events too; the model weighs the two together.)
  const double thump = peak(0, 1.9, 2.1).second / peak(1, 1.9, 2.1).second;
  const double bright = peak(0, 2.9, 3.1).second / peak(1, 2.9, 3.1).second;
  EXPECT_GT(thump, 1.5 * bright);
}

}  // namespace
}  // namespace d2m
