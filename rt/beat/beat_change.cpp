#include "beat_change.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace d2m {

BeatChange::BeatChange(const RhythmModel& model, int min_period, int max_period)
    : model_(model), pmin_(min_period), pmax_(max_period), stride_(static_cast<size_t>(max_period) + 1) {
  size_t ring = 1;
  while (ring < 2 * static_cast<size_t>(max_period) + 2) ring *= 2;
  mask_ = ring - 1;
  sums_.assign(ring * 12, 0.0);
  ratio_.assign(static_cast<size_t>(model.kinds()) * stride_, 0.0);
}

void BeatChange::reset() {
  std::fill(sums_.begin(), sums_.end(), 0.0);
  std::fill(ratio_.begin(), ratio_.end(), 0.0);
  frames_ = 0;
}

double BeatChange::distance_of_sums(const double* end, const double* mid, const double* start) {
  double dot = 0, na = 0, nb = 0;
  for (int k = 0; k < 12; ++k) {
    const double a = end[k] - mid[k], b = mid[k] - start[k];
    dot += a * b, na += a * a, nb += b * b;
  }
  if (!(na > 1e-12 && nb > 1e-12)) return std::numeric_limits<double>::quiet_NaN();
  return std::max(0.0, 1.0 - dot / std::sqrt(na * nb));
}

void BeatChange::push(const Chroma& chroma) {
  // Before the first frame the ring holds zeros: a beat reaching back before it has no chroma there.
  const auto at = [&](long t) { return &sums_[(static_cast<size_t>(t) & mask_) * 12]; };
  const long t = frames_++;
  double* now = at(t);
  const double* before = at(t - 1);
  for (size_t k = 0; k < 12; ++k) now[k] = before[k] + (std::isfinite(chroma[k]) ? chroma[k] : 0.0f);
  if (!model_.has_beat_change()) return;
  const auto kinds = static_cast<size_t>(model_.kinds());
  for (int p = pmin_; p <= pmax_; ++p) {
    const double d = t + 1 >= 2 * p ? distance_of_sums(now, at(t - p), at(t - 2 * p)) : std::numeric_limits<double>::quiet_NaN();
    const double x = std::isnan(d) ? -1.0 : RhythmModel::change_position(d);
    for (size_t k = 0; k < kinds; ++k)
      ratio_[k * stride_ + static_cast<size_t>(p)] = x < 0 ? 0.0 : model_.beat_change_log_ratio_at(static_cast<int>(k), x);
  }
}

}  // namespace d2m
