#include "bar_repetition_meter.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace d2m {

namespace {
constexpr int kQuarters = 4;
constexpr int kDim = 12 + 2 * kQuarters;  // chroma, then low and high flux per quarter of the beat
using BeatVector = std::array<double, kDim>;

void normalise(double* v, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += v[i] * v[i];
  s = std::sqrt(s);
  if (s > 0)
    for (int i = 0; i < n; ++i) v[i] /= s;
}

// Per beat interval: the chroma and the onset pattern, each of unit length, so that neither outweighs
// the other whatever the mix.
std::vector<BeatVector> beat_vectors(const FluxFeatures& f, const std::vector<double>& beats) {
  std::vector<BeatVector> out;
  const auto frames = static_cast<long>(f.frames.size());
  const auto frame_of = [&](double t) { return std::clamp(static_cast<long>(std::lround((t - f.time_offset) * f.frame_rate)), 0L, frames); };
  for (size_t i = 0; i + 1 < beats.size(); ++i) {
    const long a = frame_of(beats[i]), b = std::max(frame_of(beats[i + 1]), a + kQuarters);
    if (b > frames) break;
    BeatVector v{};
    for (long k = a; k < b; ++k)
      for (int c = 0; c < 12; ++c) v[static_cast<size_t>(c)] += f.chroma[static_cast<size_t>(k)][static_cast<size_t>(c)];
    for (int q = 0; q < kQuarters; ++q) {
      const long qa = a + (b - a) * q / kQuarters, qb = a + (b - a) * (q + 1) / kQuarters;
      for (long k = qa; k < qb; ++k) {
        v[static_cast<size_t>(12 + q)] += f.frames[static_cast<size_t>(k)][0] / static_cast<double>(qb - qa);
        v[static_cast<size_t>(12 + kQuarters + q)] += f.frames[static_cast<size_t>(k)][1] / static_cast<double>(qb - qa);
      }
    }
    normalise(v.data(), 12);
    normalise(v.data() + 12, 2 * kQuarters);
    out.push_back(v);
  }
  // Less the song's mean beat: what every beat shares would make every lag alike.
  BeatVector mean{};
  for (const BeatVector& v : out)
    for (int d = 0; d < kDim; ++d) mean[static_cast<size_t>(d)] += v[static_cast<size_t>(d)] / static_cast<double>(out.size());
  for (BeatVector& v : out) {
    for (int d = 0; d < kDim; ++d) v[static_cast<size_t>(d)] -= mean[static_cast<size_t>(d)];
    normalise(v.data(), kDim);
  }
  return out;
}

// Per beat, its mean cosine similarity with the beats 1, 2 and 4 bars of `meter` later, over the beats
// that have all three lags for every meter up to `longest`. A lag that is also a whole number of another
// meter's bars is left out: 12 beats are four bars of 3/4 and three of 4/4, and say nothing between them
// (a song in 4/4 that repeats bar by bar would otherwise lend 3/4 a third of its score).
std::vector<double> repetition_of(const std::vector<BeatVector>& v, int meter, const std::vector<int>& meters, int longest) {
  const size_t n = v.size() - 4 * static_cast<size_t>(longest);
  std::vector<int> lags;
  for (int bars : {1, 2, 4}) {
    bool shared = false;
    for (int o : meters) shared |= o != meter && (bars * meter) % o == 0;
    if (!shared) lags.push_back(bars * meter);
  }
  std::vector<double> out(n, 0.0);
  for (size_t i = 0; i < n; ++i)
    for (int lag : lags) {
      const size_t j = i + static_cast<size_t>(lag);
      for (size_t d = 0; d < kDim; ++d) out[i] += v[i][d] * v[j][d] / static_cast<double>(lags.size());
    }
  return out;
}
}  // namespace

MeterScores bar_repetition_meter(const FluxFeatures& f, const std::vector<double>& beats, const std::vector<int>& meters) {
  MeterScores out;
  out.meters = meters;
  const std::vector<BeatVector> v = beat_vectors(f, beats);
  int longest = 0;
  for (int m : meters) longest = std::max(longest, m);
  // The four-bar lag compared over twelve bars at least.
  if (longest < 1 || v.size() < static_cast<size_t>(16 * longest)) return out;
  double best = -1e300;
  for (int m : meters) {
    const std::vector<double> r = repetition_of(v, m, meters, longest);
    double s = 0;
    for (double x : r) s += x;
    out.scores.push_back(s / static_cast<double>(r.size()));
    if (out.scores.back() > best) best = out.scores.back(), out.best = m;
  }
  return out;
}

}  // namespace d2m
