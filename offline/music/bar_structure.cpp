#include "bar_structure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace d2m {

double otsu_cut(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  const double total = std::accumulate(v.begin(), v.end(), 0.0);
  double below = 0, best = -1, cut = v.empty() ? 0.0 : v.front();
  for (size_t i = 1; i < v.size(); ++i) {
    below += v[i - 1];
    const double na = static_cast<double>(i), nb = n - na;
    const double gap = below / na - (total - below) / nb;
    const double between = na * nb * gap * gap;
    if (between > best) best = between, cut = 0.5 * (v[i - 1] + v[i]);
  }
  return cut;
}

BarStructure find_bar_structure(const StructureResult& s, const std::vector<int>& beat_in_bar, double max_cut) {
  BarStructure out;
  const int n = s.frames;
  std::vector<int> starts;
  for (int k = 0; k < n && k < static_cast<int>(beat_in_bar.size()); ++k)
    if (beat_in_bar[static_cast<size_t>(k)] == 1) starts.push_back(k);
  if (starts.empty() || starts.front() != 0) starts.insert(starts.begin(), 0);  // the beats before the first bar line
  if (starts.size() < 2) return out;
  for (size_t b = 0; b < starts.size(); ++b) out.bars.push_back({starts[b], b + 1 < starts.size() ? starts[b + 1] : n, -1, -1});
  const size_t m = out.bars.size();
  const auto bar_distance = [&](size_t a, size_t b) {
    const auto& x = out.bars[a];
    const auto& y = out.bars[b];
    if (x.end - x.start != y.end - y.start) return std::numeric_limits<double>::infinity();
    double d = 0;
    for (int k = 0; k < x.end - x.start; ++k) d += s.distance_at(x.start + k, y.start + k);
    return d / (x.end - x.start);
  };
  // Each bar's nearest earlier bar, and the median over all pairs that can repeat.
  std::vector<double> nearest(m, std::numeric_limits<double>::infinity()), all;
  std::vector<int> nearest_bar(m, -1);
  all.reserve(m * (m - 1) / 2);
  for (size_t a = 1; a < m; ++a)
    for (size_t b = 0; b < a; ++b) {
      const double d = bar_distance(a, b);
      if (d == std::numeric_limits<double>::infinity()) continue;
      all.push_back(d);
      if (d < nearest[a]) nearest[a] = d, nearest_bar[a] = static_cast<int>(b);
    }
  double median = 1.0;
  if (!all.empty()) {
    std::nth_element(all.begin(), all.begin() + static_cast<long>(all.size() / 2), all.end());
    median = all[all.size() / 2];
  }
  // Otsu on the logs: repeats spread over orders of magnitude near zero, likenesses near the median.
  // The floor keeps a digital copy (distance 0) finite.
  std::vector<double> logs;
  const double floor = 1e-6 * median;
  for (size_t a = 0; a < m; ++a)
    if (nearest_bar[a] >= 0) logs.push_back(std::log(nearest[a] + floor));
  const double cut = logs.size() >= 2 ? std::min(max_cut * median, std::exp(otsu_cut(logs)) - floor) : -1.0;
  int labels = 0;
  for (size_t a = 0; a < m; ++a) {
    auto& bar = out.bars[a];
    if (nearest_bar[a] >= 0 && nearest[a] <= cut) {
      bar.repeats = nearest_bar[a];
      bar.label = out.bars[static_cast<size_t>(bar.repeats)].label;
    } else {
      bar.label = labels++;
    }
  }
  return out;
}

}  // namespace d2m
