// The complex spectral difference and the half-band decimator that feeds the constant-Q transform.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "rt/complex_onset.hpp"
#include "rt/halfband.hpp"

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

TEST(ComplexOnset, PeaksAtAnOnsetAndIsQuietOnASteadyTone) {
  const double rate = 44100;
  const int hop = 512;
  std::vector<float> s(static_cast<size_t>(4 * rate), 0.0f);
  // A steady tone from the start, and a click-like burst of another pitch at 2.0 s.
  for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<float>(0.3 * std::sin(2 * std::numbers::pi * 440 * static_cast<double>(i) / rate));
  const auto at = static_cast<size_t>(2.0 * rate);
  for (size_t i = 0; i < 4000; ++i)
    s[at + i] += static_cast<float>(0.5 * std::exp(-static_cast<double>(i) / 600.0) * std::sin(2 * std::numbers::pi * 2500 * static_cast<double>(i) / rate));
  ComplexOnset co(2 * hop, hop);
  std::vector<float> v;
  for (size_t i = 0; i + hop <= s.size(); i += hop) v.push_back(co.process(&s[i]));
  size_t peak = 10;
  for (size_t i = 10; i < v.size(); ++i)
    if (v[i] > v[peak]) peak = i;
  // Push i's frame is centred at hop * i samples.
  EXPECT_NEAR(static_cast<double>(peak) * hop / rate, 2.0, 0.03);
  double steady = 0;
  for (size_t i = 20; i < 150; ++i) steady = std::max(steady, static_cast<double>(v[i]));
  EXPECT_LT(steady, 0.05 * v[peak]) << "a steady tone is predicted, not an onset";
}

}  // namespace
}  // namespace d2m
