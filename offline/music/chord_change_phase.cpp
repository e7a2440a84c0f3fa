#include "chord_change_phase.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace d2m {

int chord_change_phase(const FluxFeatures& f, const std::vector<double>& beats, int meter) {
  if (meter < 1 || beats.size() < 2) return -1;
  const auto frames = static_cast<long>(std::min(f.frames.size(), f.chroma.size()));
  const auto frame_of = [&](double t) { return std::clamp(static_cast<long>(std::lround((t - f.time_offset) * f.frame_rate)), 0L, frames); };
  const auto m = static_cast<size_t>(meter);
  std::vector<double> change(m, 0.0), count(m, 0.0);
  std::array<double, 12> before{}, now{};
  for (size_t i = 0; i + 1 < beats.size(); ++i) {
    now.fill(0.0);
    for (long k = frame_of(beats[i]); k < frame_of(beats[i + 1]); ++k)
      for (size_t c = 0; c < 12; ++c) now[c] += f.chroma[static_cast<size_t>(k)][c];
    double dot = 0, a = 0, b = 0;
    for (size_t c = 0; c < 12; ++c) dot += now[c] * before[c], a += now[c] * now[c], b += before[c] * before[c];
    if (i > 0 && a > 0 && b > 0) {
      change[i % m] += 1 - dot / std::sqrt(a * b);
      count[i % m] += 1;
    }
    before = now;
  }
  if (*std::min_element(count.begin(), count.end()) < 2) return -1;
  size_t best = 0;
  for (size_t p = 1; p < m; ++p)
    if (change[p] / count[p] > change[best] / count[best]) best = p;
  return static_cast<int>(best);
}

}  // namespace d2m
