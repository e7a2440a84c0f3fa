#include "latency_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace d2m {

Summary summarize(std::vector<double> v) {
  Summary s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return v[std::min(v.size() - 1, static_cast<size_t>(std::floor(p * static_cast<double>(v.size() - 1) + 0.5)))]; };
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  s.p50 = q(0.5);
  s.p90 = q(0.9);
  s.p999 = q(0.999);
  s.max = v.back();
  return s;
}

namespace {

// Correlation of the played click at `click` with what was heard `lag` frames later.
double correlation(const ClickTrack& t, const std::vector<float>& heard, std::int64_t click, std::int64_t lag) {
  double sum = 0;
  const auto n = static_cast<std::int64_t>(heard.size());
  for (int i = 0; i < t.click_frames; ++i) {
    const std::int64_t a = click + i, b = click + lag + i;
    if (b >= n) break;
    sum += static_cast<double>(t.samples[static_cast<size_t>(a)]) * heard[static_cast<size_t>(b)];
  }
  return sum;
}

}  // namespace

RoundTrip measure_round_trip(const ClickTrack& t, const std::vector<float>& heard, int max_lag) {
  RoundTrip r;
  const size_t first = std::min<size_t>(t.clicks.size(), 4);
  if (first == 0) return r;
  // A cable may invert the signal: the magnitude of the correlation counts.
  double best = 0, energy = 0;
  std::int64_t best_lag = -1;
  for (size_t k = 0; k < first; ++k)
    for (int i = 0; i < t.click_frames; ++i) energy += std::pow(t.samples[static_cast<size_t>(t.clicks[k] + i)], 2);
  for (std::int64_t lag = 0; lag <= max_lag; ++lag) {
    double c = 0;
    for (size_t k = 0; k < first; ++k) c += correlation(t, heard, t.clicks[k], lag);
    if (std::abs(c) > best) best = std::abs(c), best_lag = lag;
  }
  // Heard back at least 1 % of the played energy's worth of correlation (-40 dB), or nothing came back.
  if (best_lag < 0 || best < 0.01 * energy) return r;
  const int window = std::max(1, static_cast<int>(0.002 * t.rate));
  for (std::int64_t c : t.clicks) {
    if (c + best_lag + window + t.click_frames >= static_cast<std::int64_t>(heard.size())) break;
    double b = 0;
    std::int64_t at = best_lag;
    for (std::int64_t lag = std::max<std::int64_t>(0, best_lag - window); lag <= best_lag + window; ++lag) {
      const double v = std::abs(correlation(t, heard, c, lag));
      if (v > b) b = v, at = lag;
    }
    r.per_click_frames.push_back(static_cast<double>(at));
  }
  if (r.per_click_frames.empty()) return r;
  r.found = true;
  const Summary s = summarize(r.per_click_frames);
  r.frames = s.p50;
  r.mean_ms = s.mean / t.rate * 1000.0;
  double var = 0;
  for (double f : r.per_click_frames) var += (f - s.mean) * (f - s.mean);
  r.jitter_ms = std::sqrt(var / static_cast<double>(r.per_click_frames.size())) / t.rate * 1000.0;
  return r;
}

BeatFigures match_beats(const ClickTrack& t, double rt_frames, const std::vector<BeatRecord>& beats, double tol) {
  BeatFigures f;
  f.clicks = static_cast<int>(t.clicks.size());
  std::vector<double> heard(t.clicks.size());
  for (size_t k = 0; k < t.clicks.size(); ++k) heard[k] = (static_cast<double>(t.clicks[k]) + rt_frames) / t.rate;
  std::vector<bool> taken(heard.size(), false);
  for (const BeatRecord& b : beats) {
    const auto it = std::lower_bound(heard.begin(), heard.end(), b.predicted_s);
    size_t best = heard.size();
    double d = tol;
    for (auto j = it - std::min<std::ptrdiff_t>(it - heard.begin(), 1); j != heard.end() && j <= it; ++j) {
      if (std::abs(*j - b.predicted_s) <= d) d = std::abs(*j - b.predicted_s), best = static_cast<size_t>(j - heard.begin());
    }
    if (best == heard.size() || taken[best]) {
      ++f.unmatched_beats;
      continue;
    }
    taken[best] = true;
    ++f.matched;
    f.detection_ms.push_back((static_cast<double>(b.emitted_frame) / t.rate - heard[best]) * 1000.0);
    f.prediction_ms.push_back((b.predicted_s - heard[best]) * 1000.0);
    f.pipeline_ms.push_back((static_cast<double>(b.emitted_frame) / t.rate - b.predicted_s) * 1000.0);
    f.engine_ms.push_back(b.engine_ms);
  }
  return f;
}

}  // namespace d2m
