#include "tap_source.hpp"

#include <algorithm>
#include <cmath>

namespace d2m {

void TapSource::tap(std::int64_t us) {
  std::lock_guard<std::mutex> lock(m_);
  if (count_ > 0 && (us - us_[static_cast<size_t>((count_ - 1) % kRun)] > 2000000 || us < us_[static_cast<size_t>((count_ - 1) % kRun)])) count_ = 0;
  us_[static_cast<size_t>(count_ % kRun)] = us;
  ++count_;
  if (count_ < 2) return;
  // Least squares over the run's last taps: us = a + b * index, index counted from the newest tap.
  const std::int64_t n = std::min<std::int64_t>(count_, kRun);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::int64_t k = count_ - n; k < count_; ++k) {
    const double x = static_cast<double>(k - (count_ - 1)), y = static_cast<double>(us_[static_cast<size_t>(k % kRun)] - us);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double d = static_cast<double>(n) * sxx - sx * sx;
  if (d <= 0) return;
  const double b = (static_cast<double>(n) * sxy - sx * sy) / d, a = (sy - b * sx) / static_cast<double>(n);
  if (b <= 0) return;
  grid_.ref_us = us + static_cast<std::int64_t>(std::llround(a));
  grid_.beat = static_cast<double>(count_ - 1);
  grid_.bpm = 60e6 / b;
  grid_.meter = meter_;
  grid_.present = grid_.playing = count_ >= kMinTaps;
  ++grid_.version;
  cell_.write(grid_);
}

void TapSource::clear() {
  std::lock_guard<std::mutex> lock(m_);
  count_ = 0;
  grid_.present = grid_.playing = false;
  ++grid_.version;
  cell_.write(grid_);
}

}  // namespace d2m
