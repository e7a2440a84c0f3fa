#include "onset.hpp"

#include <algorithm>
#include <cmath>

namespace d2m {

ConstantQConfig onset_cq_config(double sample_rate, int hop) {
  ConstantQConfig c;
  c.sample_rate = sample_rate;
  c.hop = hop;
  c.min_hz = 65.4064;   // C2
  c.bins = 6 * 12 + 1;  // to C8
  c.window_scale = 1.0;
  c.max_window = static_cast<int>(std::lround(1024.0 * sample_rate / 22050.0));
  return c;
}

OnsetDetector::OnsetDetector(int bins)
    : bins_(bins), prev_(static_cast<size_t>(bins)), cur_(static_cast<size_t>(bins)), next_(static_cast<size_t>(bins)) {}

float OnsetDetector::compress(float m) { return std::log1p(1000.0f * m); }

void OnsetDetector::reset() {
  std::fill(prev_.begin(), prev_.end(), 0.0f);
  std::fill(cur_.begin(), cur_.end(), 0.0f);
  std::fill(next_.begin(), next_.end(), 0.0f);
  seen_ = 0;
}

float OnsetDetector::push(const float* magnitudes) {
  std::swap(prev_, cur_);
  std::swap(cur_, next_);
  for (int k = 0; k < bins_; ++k) next_[static_cast<size_t>(k)] = compress(magnitudes[k]);
  if (++seen_ < 3) return 0.0f;
  float sum = 0.0f;
  for (int k = 0; k < bins_; ++k) {
    const auto i = static_cast<size_t>(k);
    float prev_pow = prev_[i];
    if (k > 0) prev_pow = std::max(prev_pow, prev_[i - 1]);
    if (k + 1 < bins_) prev_pow = std::max(prev_pow, prev_[i + 1]);
    const float lo = std::min(cur_[i], next_[i]), hi = std::max(cur_[i], next_[i]);
    if (lo >= prev_pow) sum += hi - prev_pow;
  }
  return sum;
}

}  // namespace d2m
