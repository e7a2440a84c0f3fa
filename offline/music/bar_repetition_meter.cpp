#include "bar_repetition_meter.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace d2m {

namespace {
constexpr int kBeatQuarters = 4;
constexpr size_t kMaxBarLag = 24;  // beats: six bars of 4/4, eight of 3/4
constexpr int kRepetitionVectorDim = 12 + 2 * kBeatQuarters;  // chroma, then low and high flux per quarter of the beat
using RepetitionVector = std::array<double, kRepetitionVectorDim>;

void normalise_run(double* v, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += v[i] * v[i];
  s = std::sqrt(s);
  if (s > 0)
    for (int i = 0; i < n; ++i) v[i] /= s;
}

// Per beat interval: the chroma and the onset pattern, each of unit length, so that neither outweighs
// the other whatever the mix.
std::vector<RepetitionVector> repetition_vectors(const FluxFeatures& f, const std::vector<double>& beats) {
  std::vector<RepetitionVector> out;
  const auto frames = static_cast<long>(std::min(f.frames.size(), f.chroma.size()));  // no chroma: no vectors
  const auto frame_of = [&](double t) { return std::clamp(static_cast<long>(std::lround((t - f.time_offset) * f.frame_rate)), 0L, frames); };
  for (size_t i = 0; i + 1 < beats.size(); ++i) {
    const long a = frame_of(beats[i]), b = std::max(frame_of(beats[i + 1]), a + kBeatQuarters);
    if (b > frames) break;
    RepetitionVector v{};
    for (long k = a; k < b; ++k)
      for (int c = 0; c < 12; ++c) v[static_cast<size_t>(c)] += f.chroma[static_cast<size_t>(k)][static_cast<size_t>(c)];
    for (int q = 0; q < kBeatQuarters; ++q) {
      const long qa = a + (b - a) * q / kBeatQuarters, qb = a + (b - a) * (q + 1) / kBeatQuarters;
      for (long k = qa; k < qb; ++k) {
        v[static_cast<size_t>(12 + q)] += f.frames[static_cast<size_t>(k)][0] / static_cast<double>(qb - qa);
        v[static_cast<size_t>(12 + kBeatQuarters + q)] += f.frames[static_cast<size_t>(k)][1] / static_cast<double>(qb - qa);
      }
    }
    normalise_run(v.data(), 12);
    normalise_run(v.data() + 12, 2 * kBeatQuarters);
    out.push_back(v);
  }
  // Less the song's mean beat: what every beat shares would make every lag alike.
  RepetitionVector mean{};
  for (const RepetitionVector& v : out)
    for (int d = 0; d < kRepetitionVectorDim; ++d) mean[static_cast<size_t>(d)] += v[static_cast<size_t>(d)] / static_cast<double>(out.size());
  for (RepetitionVector& v : out) {
    for (int d = 0; d < kRepetitionVectorDim; ++d) v[static_cast<size_t>(d)] -= mean[static_cast<size_t>(d)];
    normalise_run(v.data(), kRepetitionVectorDim);
  }
  return out;
}

// Mean cosine similarity of beats `lag` apart, over the beats that have every lag up to `longest`.
double lag_similarity(const std::vector<RepetitionVector>& v, size_t lag, size_t longest) {
  const size_t n = v.size() - longest;
  double s = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t d = 0; d < kRepetitionVectorDim; ++d) s += v[i][d] * v[i + lag][d];
  return s / static_cast<double>(n);
}
}  // namespace

MeterScores bar_repetition_meter(const FluxFeatures& f, const std::vector<double>& beats, const std::vector<int>& meters) {
  MeterScores out;
  out.meters = meters;
  const std::vector<RepetitionVector> v = repetition_vectors(f, beats);
  // Lags up to 24 beats, compared over 40 beats at least.
  if (v.size() < 64) return out;
  std::vector<double> similarity(kMaxBarLag + 1, 0.0);
  for (size_t lag = 1; lag <= kMaxBarLag; ++lag) similarity[lag] = lag_similarity(v, lag, kMaxBarLag);
  double best = -1e300;
  for (int m : meters) {
    double bar = 0, other = 0;
    int bars = 0, others = 0;
    for (size_t lag = 1; lag <= kMaxBarLag; ++lag)
      if (m > 0 && lag % static_cast<size_t>(m) == 0)
        bar += similarity[lag], ++bars;
      else
        other += similarity[lag], ++others;
    out.scores.push_back(bars > 0 && others > 0 ? bar / bars - other / others : -1e300);
    if (out.scores.back() > best) best = out.scores.back(), out.best = m;
  }
  return out;
}

}  // namespace d2m
