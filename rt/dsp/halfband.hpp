#pragma once
// Halves a sample rate: a 63-tap windowed-sinc (Blackman) low-pass at a quarter of the input rate, keeping
// every second sample. Used where one stage wants the full band (the complex spectral difference hears
// cymbals above 11 kHz) and the next wants half the rate (the constant-Q transform). Its delay is 31
// input samples. Allocated at construction; process() allocates nothing.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <numbers>
#include <vector>

namespace d2m {

class HalfbandDecimator {
 public:
  static constexpr int kTaps = 63;
  static constexpr int kDelay = (kTaps - 1) / 2;  // input samples

  HalfbandDecimator() : taps_(kTaps), x_(kHistory + kChunk, 0.0f), even_((kHistory + kChunk) / 2), odd_((kHistory + kChunk) / 2) {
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
  // n input samples (n even) to n / 2 output samples; `out` may be `in` (each chunk is read before any of
  // its outputs is written, and outputs never run ahead of inputs).
  void process(const float* in, size_t n, float* out) {
    for (size_t done = 0; done < n; done += kChunk) {
      const size_t c = std::min(kChunk, n - done);
      std::copy(in + done, in + done + c, x_.begin() + kHistory);
      run(c, out + done / 2);
      std::copy(x_.begin() + static_cast<long>(c), x_.begin() + static_cast<long>(c + kHistory), x_.begin());
    }
  }

 private:
  static constexpr size_t kHistory = kTaps - 1;  // input samples kept from before the chunk
  static constexpr size_t kChunk = 512;

  // Output j of a chunk sees the kTaps samples x_[2j + 1 .. 2j + kTaps]. A half-band filter's taps are
  // zero at even distances from the centre (except the centre), so only the centre and the taps at odd
  // distances are summed: the odd-indexed samples against taps 0, 2, 4 ..., the centre an even-indexed
  // one. The two phases are split first; then kBlock outputs at a time are summed tap by tap in
  // registers (side by side, so the additions vectorise; each output's in the same order as one at a
  // time, so the result is the same to the bit), and stored once.
  void run(size_t c, float* out) {
    const size_t outs = c / 2, phase = (kHistory + c) / 2;
    for (size_t i = 0; i < phase; ++i) even_[i] = x_[2 * i], odd_[i] = x_[2 * i + 1];
    const float centre = taps_[kDelay];
    constexpr size_t kOdd = static_cast<size_t>(kTaps + 1) / 2, kBlock = 16;
    using v4 = float __attribute__((vector_size(16)));
    const auto at = [](const float* p) {
      v4 v;
      std::memcpy(&v, p, sizeof v);
      return v;
    };
    size_t j0 = 0;
    for (; j0 + kBlock <= outs; j0 += kBlock) {
      const float* e = even_.data() + j0 + kDelay / 2 + 1;
      v4 a0 = centre * at(e), a1 = centre * at(e + 4), a2 = centre * at(e + 8), a3 = centre * at(e + 12);
      for (size_t m = 0; m < kOdd; ++m) {
        const float t = taps_[2 * m];
        const float* o = odd_.data() + m + j0;
        a0 += t * at(o), a1 += t * at(o + 4), a2 += t * at(o + 8), a3 += t * at(o + 12);
      }
      std::memcpy(out + j0, &a0, sizeof a0);
      std::memcpy(out + j0 + 4, &a1, sizeof a1);
      std::memcpy(out + j0 + 8, &a2, sizeof a2);
      std::memcpy(out + j0 + 12, &a3, sizeof a3);
    }
    for (size_t j = j0; j < outs; ++j) {
      float acc = centre * even_[j + kDelay / 2 + 1];
      for (size_t m = 0; m < kOdd; ++m) acc += taps_[2 * m] * odd_[j + m];
      out[j] = acc;
    }
  }

  std::vector<float> taps_, x_, even_, odd_;
};

}  // namespace d2m
