#include "structure.hpp"

#include "select_ranks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <thread>

namespace d2m {
namespace {

// W of eq. 5: low (kHarmonicWeight) at the lags where harmonics of one tone fall (octave 12,
// octave+fifth 19, two octaves 24, two octaves+fifth... 29 as the paper gives), 1 elsewhere.
constexpr int kHarmonicLags[] = {0, 12, 19, 24, 29};
constexpr double kHarmonicWeight = 0.05;

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) { return parent[static_cast<size_t>(x)] == x ? x : parent[static_cast<size_t>(x)] = find(parent[static_cast<size_t>(x)]); }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
};

// Each frame scaled to unit length, in double.
std::vector<double> unit_frames(const float* x, size_t frames, int bins) {
  std::vector<double> out(frames * static_cast<size_t>(bins));
  for (size_t f = 0; f < frames; ++f) {
    const float* v = x + f * static_cast<size_t>(bins);
    double norm = 0;
    for (int n = 0; n < bins; ++n) norm += double(v[n]) * v[n];
    norm = norm > 0 ? 1.0 / std::sqrt(norm) : 0.0;
    for (int n = 0; n < bins; ++n) out[f * static_cast<size_t>(bins) + static_cast<size_t>(n)] = v[n] * norm;
  }
  return out;
}

// The distance of two frames already of unit length.
double unit_distance(const double* x, const double* y, int bins) {
  double dv[256];
  const int nb = std::min(bins, 256);
  double sum = 0, sq = 0;
  for (int n = 0; n < nb; ++n) {
    dv[n] = std::abs(x[n] - y[n]);
    sum += dv[n];
    sq += dv[n] * dv[n];
  }
  // d = sum over lags m of W(m) R(m). W is 1 but at the harmonic lags, so d is the sum of R over every
  // lag, which is the sum over all pairs n <= n' of dv[n] dv[n'] = (sum^2 + sum of squares) / 2, less
  // (1 - W) R(m) at those few lags: a handful of dot products instead of one per lag.
  double d = 0.5 * (sum * sum + sq);
  for (const int m : kHarmonicLags) {
    if (m >= nb) break;
    double r = 0;
    for (int n = 0; n + m < nb; ++n) r += dv[n + m] * dv[n];
    d -= (1.0 - kHarmonicWeight) * r;
  }
  return d;
}
}  // namespace

std::string segment_label(int index) {
  std::string name(1, static_cast<char>('A' + index % 26));
  if (index >= 26) name += std::to_string(index / 26);
  return name;
}

double timbre_robust_distance(const float* x, const float* y, int bins) {
  const std::vector<double> ux = unit_frames(x, 1, bins), uy = unit_frames(y, 1, bins);
  return unit_distance(ux.data(), uy.data(), bins);
}

void StructureResult::filtered_lags(int first, int count, std::vector<float>* out, std::vector<float>& scratch) const {
  // The lags' diagonals copied out row by row: in row i, lags first..first+count-1 are neighbouring
  // columns, where along one diagonal each value lies in another row.
  const int half = morph_half;
  for (int b = 0; b < count; ++b) out[b].assign(static_cast<size_t>(std::max(0, frames - (first + b))), 0.0f);
  for (int i = std::max(0, first); i < frames; ++i) {
    const float* row = &similarity[tri(i, 0)];
    for (int b = 0; b < count; ++b) {
      const int l = first + b;
      if (l >= 0 && l <= i) out[b][static_cast<size_t>(i - l)] = row[i - l];
    }
  }
  for (int b = 0; b < count; ++b) {
    std::vector<float>& v = out[b];
    const int len = static_cast<int>(v.size());
    scratch.resize(static_cast<size_t>(len));
    float* eroded = scratch.data();
    for (int k = 0; k < len; ++k) {
      float m = 1.0f;
      for (int t = std::max(0, k - half); t <= std::min(len - 1, k + half); ++t) m = std::min(m, v[static_cast<size_t>(t)]);
      eroded[k] = m;
    }
    for (int k = 0; k < len; ++k) {
      float m = 0.0f;
      for (int t = std::max(0, k - half); t <= std::min(len - 1, k + half); ++t) m = std::max(m, eroded[t]);
      v[static_cast<size_t>(k)] = m;
    }
  }
}

StructureResult analyze_structure(const std::vector<float>& frames, int bins, const StructureParams& p) {
  StructureResult res;
  const int n = bins > 0 ? static_cast<int>(frames.size()) / bins : 0;
  res.frames = n;
  if (n == 0) return res;
  const auto N = static_cast<size_t>(n);
  const size_t cells = StructureResult::tri(n - 1, n - 1) + 1;
  // d into the similarity's own storage, then S = 1/d (eq. 6) in place, with eps so that identical
  // frames stay finite; scaled to [0, 1].
  auto& sim = res.similarity;
  sim.assign(cells, 0.0f);
  // Every pair, on two threads: rows interleaved, so that both get as many pairs.
  const std::vector<double> unit = unit_frames(frames.data(), N, bins);
  double row_max[2] = {0, 0};
  auto rows = [&](int first) {
    for (int i = first; i < n; i += 2)
      for (int j = 0; j < i; ++j) {
        const double v = unit_distance(&unit[static_cast<size_t>(i) * bins], &unit[static_cast<size_t>(j) * bins], bins);
        sim[StructureResult::tri(i, j)] = static_cast<float>(v);
        row_max[first] = std::max(row_max[first], v);
      }
  };
  {
    std::thread other(rows, 1);
    rows(0);
    other.join();
  }
  const double dmax = std::max(row_max[0], row_max[1]);
  const double eps = std::max(1e-9, 0.02 * dmax);
  for (auto& v : sim) v = static_cast<float>(eps / (v + eps));
  // Erosion then dilation along time, lag by lag, computed where they are needed rather than kept: a
  // second matrix would be as large as the similarity (160 MB for an hour of 9,000 beats).
  res.morph_half = p.morph_length / 2;
  // Threshold at a quantile of the filtered values at admissible lags, and the median for the growth below.
  constexpr int kLagBlock = 16;
  std::vector<float> lag_values[kLagBlock], scratch;
  const auto admissible = [&](auto&& visit) {
    for (int l = p.min_lag; l < n; l += kLagBlock) {
      const int count = std::min(kLagBlock, n - l);
      res.filtered_lags(l, count, lag_values, scratch);
      for (int b = 0; b < count; ++b)
        for (float v : lag_values[b]) visit(v);
    }
  };
  const size_t count = n > p.min_lag ? StructureResult::tri(n - 1 - p.min_lag, n - 1 - p.min_lag) + 1 : 0;
  if (count == 0) {
    res.segments.push_back({0, n, "A"});
    return res;
  }
  const size_t q = std::min(count - 1, static_cast<size_t>(p.threshold_quantile * static_cast<double>(count)));
  const std::array<float, 2> quantiles = select_ranks(admissible, count, {q, count / 2});
  const float thr = quantiles[0], low = quantiles[1];
  std::vector<float> beside[3];  // the filtered values at lags l - 1, l, l + 1
  for (int l = p.min_lag; l < n; ++l) {
    if (p.lag_multiple > 0 && l % p.lag_multiple != 0) continue;
    res.filtered_lags(l - 1, 3, beside, scratch);
    int run = -1;
    for (int i = l; i <= n; ++i) {
      // Above the threshold and a peak across lags: a held chord makes neighbouring lags similar too,
      // but the repeat is at the lag where the match is best.
      const auto at = [&](int lag) {
        const std::vector<float>& v = beside[lag - (l - 1)];
        return lag >= 0 && i < n && i >= lag ? v[static_cast<size_t>(i - lag)] : 0.0f;
      };
      const bool on = i < n && at(l) > thr && at(l) >= at(l - 1) && at(l) >= at(l + 1);
      if (on && run < 0) run = i;
      if (!on && run >= 0) {
        if (i - run >= p.min_run) res.repetitions.push_back({run, i, l});
        run = -1;
      }
    }
  }
  // Keep the dominant repeats: longest first, dropping runs at nearly the same lag (within min_lag) that
  // overlap a kept one, which are the smear of one repeat across neighbouring lags. Then grow each kept
  // run at both ends while the unfiltered time-lag value stays above a lower (median) threshold, since
  // erosion and the threshold eat the first beats of a repeat whose timbre changed.
  {
    std::sort(res.repetitions.begin(), res.repetitions.end(),
              [](const Repetition& a, const Repetition& b) { return a.end - a.start > b.end - b.start; });
    std::vector<Repetition> kept;
    for (const auto& r : res.repetitions) {
      bool redundant = false;
      for (const auto& k : kept)
        if (std::abs(k.lag - r.lag) < p.min_lag && std::min(k.end, r.end) > std::max(k.start, r.start)) redundant = true;
      if (!redundant) kept.push_back(r);
    }
    for (auto& r : kept) {
      while (r.start - 1 >= r.lag && res.time_lag_at(r.start - 1, r.lag) > low) --r.start;
      while (r.end < n && res.time_lag_at(r.end, r.lag) > low) ++r.end;
    }
    std::sort(kept.begin(), kept.end(), [](const Repetition& a, const Repetition& b) { return a.start < b.start; });
    res.repetitions = kept;
  }
  // Segment boundaries where repetitions start and end (at both ends of the repeat), merged when close.
  std::vector<int> cuts = {0, n};
  for (const auto& r : res.repetitions) cuts.insert(cuts.end(), {r.start, r.end, r.start - r.lag, r.end - r.lag});
  std::sort(cuts.begin(), cuts.end());
  std::vector<int> merged;
  for (int c : cuts) {
    if (c < 0 || c > n) continue;
    if (merged.empty() || c - merged.back() >= p.min_segment) merged.push_back(c);
    else if (c == n) merged.back() = n;
  }
  if (merged.back() != n) merged.push_back(n);
  std::vector<std::pair<int, int>> segs;
  for (size_t k = 0; k + 1 < merged.size(); ++k) segs.emplace_back(merged[k], merged[k + 1]);
  // Two segments are the same phrase when one repetition maps most of the later one onto the earlier.
  UnionFind uf(segs.size());
  std::vector<std::vector<Repetition>> at_lag(N + 2);  // the repetitions by lag, for the lags near a pair's
  for (const auto& r : res.repetitions) at_lag[static_cast<size_t>(r.lag)].push_back(r);
  for (size_t b = 0; b < segs.size(); ++b)
    for (size_t a = 0; a < b; ++a) {
      const int lag = segs[b].first - segs[a].first;
      const int len = segs[b].second - segs[b].first;
      if (std::abs((segs[a].second - segs[a].first) - len) > p.min_segment) continue;
      int covered = 0;
      for (int near = std::max(0, lag - 1); near <= std::min(n, lag + 1); ++near)
        for (const auto& r : at_lag[static_cast<size_t>(near)])
          covered += std::max(0, std::min(r.end, segs[b].second) - std::max(r.start, segs[b].first));
      if (covered >= p.match_fraction * len) uf.unite(static_cast<int>(a), static_cast<int>(b));
    }
  std::vector<int> label_of(segs.size(), -1);
  int next = 0;
  for (size_t s = 0; s < segs.size(); ++s) {
    const int root = uf.find(static_cast<int>(s));
    if (label_of[static_cast<size_t>(root)] < 0) label_of[static_cast<size_t>(root)] = next++;
    const int l = label_of[static_cast<size_t>(root)];
    res.segments.push_back({segs[s].first, segs[s].second, segment_label(l)});
  }
  return res;
}

}  // namespace d2m
