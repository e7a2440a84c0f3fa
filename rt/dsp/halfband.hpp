#pragma once
// Halves a sample rate: a 63-tap windowed-sinc (Blackman) low-pass at a quarter of the input rate, keeping
// every second sample. Used where one stage wants the full band (the complex spectral difference hears
// cymbals above 11 kHz) and the next wants half the rate (the constant-Q transform). Its delay is 31
// input samples. Allocated at construction; process() allocates nothing.
#include <cmath>
#include <numbers>
#include <vector>

namespace d2m {

class HalfbandDecimator {
 public:
  static constexpr int kTaps = 63;
  static constexpr int kDelay = (kTaps - 1) / 2;  // input samples

  HalfbandDecimator() : taps_(kTaps), hist_(2 * kTaps, 0.0f) {
    double sum = 0;
    for (int i = 0; i < kTaps; ++i) {
      const double x = i - (kTaps - 1) / 2.0;
      const double sinc = x == 0 ? 0.5 : std::sin(std::numbers::pi * 0.5 * x) / (std::numbers::pi * x);
      const double w = 0.42 - 0.5 * std::cos(2 * std::numbers::pi * i / (kTaps - 1)) + 0.08 * std::cos(4 * std::numbers::pi * i / (kTaps - 1));
      taps_[static_cast<size_t>(i)] = static_cast<float>(sinc * w);
      sum += sinc * w;
    }
    for (auto& t : taps_) t = static_cast<float>(t / sum);
  }
  // n input samples (n even) to n / 2 output samples.
  void process(const float* in, size_t n, float* out) {
    for (size_t i = 0; i < n; ++i) {
      // A doubled ring: the newest kTaps samples are always contiguous at hist_[pos_ .. pos_ + kTaps).
      hist_[pos_] = hist_[pos_ + kTaps] = in[i];
      pos_ = (pos_ + 1) % kTaps;
      if (i % 2 == 1) {
        // A half-band filter's taps are zero at even distances from the centre (except the centre):
        // only the centre and the taps at odd distances (even k, as the centre is at k = 31) are summed.
        const float* h = &hist_[pos_];
        float acc = taps_[kDelay] * h[kDelay];
        for (int k = 0; k < kTaps; k += 2) acc += taps_[static_cast<size_t>(k)] * h[k];
        out[i / 2] = acc;
      }
    }
  }

 private:
  std::vector<float> taps_, hist_;
  size_t pos_ = 0;
};

}  // namespace d2m
