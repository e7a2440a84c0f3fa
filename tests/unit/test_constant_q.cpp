// The constant-Q kernel against a direct sum, tone selectivity, and the sliding call.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "rt/dsp/constant_q.hpp"

namespace d2m {
namespace {

// The definition: X[k] = sum_n x[n] w_k[n] e^{-i 2 pi f_k n / fs} / N_k, over a window of N_k samples
// centred in the frame.
std::complex<double> direct_cq(const std::vector<float>& frame, const ConstantQ& cq, int k) {
  const auto& c = cq.config();
  const double q = c.window_scale / (std::pow(2.0, 1.0 / c.bins_per_octave) - 1.0);
  const double f = cq.bin_hz(k);
  int n = static_cast<int>(std::ceil(q * c.sample_rate / f));
  if (c.max_window > 0) n = std::min(n, c.max_window);
  const int start = (cq.fft_size() - n) / 2;
  std::complex<double> acc = 0;
  for (int i = 0; i < n; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * (i + 0.5) / n);
    acc += static_cast<double>(frame[static_cast<size_t>(start + i)]) * w *
           std::exp(std::complex<double>(0, -2 * std::numbers::pi * f * i / c.sample_rate)) / static_cast<double>(n);
  }
  return acc;
}

TEST(ConstantQ, MatchesTheDirectSum) {
  ConstantQ cq(ConstantQConfig{});
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0, 0.3f);
  std::vector<float> frame(static_cast<size_t>(cq.fft_size()));
  for (auto& s : frame) s = g(rng);
  for (int i = 0; i < cq.fft_size(); ++i) frame[static_cast<size_t>(i)] += 0.5f * std::sin(2 * 3.14159265f * 440.0f * i / 22050.0f);
  std::vector<std::complex<double>> fast(static_cast<size_t>(cq.bins()));
  cq.transform(frame.data(), fast.data());
  double err = 0, ref = 0;
  for (int k = 0; k < cq.bins(); ++k) {
    const auto d = direct_cq(frame, cq, k);
    err += std::norm(fast[static_cast<size_t>(k)] - d);
    ref += std::norm(d);
  }
  EXPECT_LE(std::sqrt(err / ref), 1e-3);
}

TEST(ConstantQ, EveryNotePeaksInItsOwnBin) {
  ConstantQ cq(ConstantQConfig{});
  std::vector<float> frame(static_cast<size_t>(cq.fft_size()));
  std::vector<std::complex<double>> x(static_cast<size_t>(cq.bins()));
  for (int k = 0; k < cq.bins(); ++k) {
    const double f = cq.bin_hz(k);
    for (int i = 0; i < cq.fft_size(); ++i) frame[static_cast<size_t>(i)] = static_cast<float>(std::sin(2 * std::numbers::pi * f * i / 22050.0));
    cq.transform(frame.data(), x.data());
    const double own = std::abs(x[static_cast<size_t>(k)]);
    for (int j : {k - 1, k + 1}) {
      if (j < 0 || j >= cq.bins()) continue;
      EXPECT_GE(20 * std::log10(own / std::abs(x[static_cast<size_t>(j)])), 20.0) << "note " << k << " vs " << j;
    }
  }
}

TEST(ConstantQ, SlidingCallEqualsTransformOfTheLastWindow) {
  ConstantQConfig cfg;
  ConstantQ cq(cfg);
  EXPECT_EQ(cq.latency_samples(), cq.fft_size() / 2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> signal(static_cast<size_t>(cq.fft_size() + 10 * cfg.hop));
  for (auto& s : signal) s = u(rng);
  std::vector<float> mags(static_cast<size_t>(cq.bins()));
  const int hops = static_cast<int>(signal.size()) / cfg.hop;
  for (int h = 0; h < hops; ++h) cq.process(signal.data() + h * cfg.hop, mags.data());
  std::vector<float> last(signal.end() - cq.fft_size(), signal.end());
  std::vector<std::complex<double>> x(static_cast<size_t>(cq.bins()));
  cq.transform(last.data(), x.data());
  for (int k = 0; k < cq.bins(); ++k) EXPECT_NEAR(mags[static_cast<size_t>(k)], std::abs(x[static_cast<size_t>(k)]), 1e-5);
}

}  // namespace
}  // namespace d2m
