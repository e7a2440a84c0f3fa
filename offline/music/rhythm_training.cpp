#include "rhythm_training.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <numeric>

#include <Eigen/Dense>
#include <numbers>
#include <sstream>

#include "rt/beat/beat_change.hpp"
#include "rt/core/error.hpp"

namespace d2m {

std::vector<AnnotatedBeat> read_annotated_beats(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open");
  std::vector<AnnotatedBeat> out;
  std::string line;
  int no = 0;
  while (std::getline(f, line)) {
    ++no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream l(line);
    AnnotatedBeat b{0, 0};
    if (!(l >> b.time_s) || !std::isfinite(b.time_s)) throw InputError(path + ":" + std::to_string(no) + ": expected a beat time in seconds");
    if (!(l >> b.position)) b.position = 0;
    if (!out.empty() && b.time_s <= out.back().time_s)
      throw InputError(path + ":" + std::to_string(no) + ": beat times must increase");
    out.push_back(b);
  }
  return out;
}

namespace {
constexpr int kDim = RhythmModel::kDim;
using Point = std::array<float, kDim>;
using Vec = Eigen::Matrix<double, kDim, 1>;
using Mat = Eigen::Matrix<double, kDim, kDim>;

// EM for a mixture of `g` full-covariance Gaussians, started from the points sorted by their sum and
// cut into equal parts (deterministic: the same data gives the same model).
std::vector<RhythmModel::Component> fit_mixture(std::vector<Point> pts, int g) {
  std::vector<RhythmModel::Component> comp(static_cast<size_t>(g));
  constexpr double kFloor = 1e-3;  // variance floor: features are quantised near zero
  auto set = [](RhythmModel::Component& c, double w, const Vec& m, const Mat& cov) {
    c.weight = static_cast<float>(w);
    int t = 0;
    for (int r = 0; r < kDim; ++r) {
      c.mean[r] = static_cast<float>(m(r));
      for (int q = r; q < kDim; ++q) c.cov[t++] = static_cast<float>(cov(r, q));
    }
  };
  if (pts.empty()) {
    for (auto& c : comp) set(c, 1.0 / g, Vec::Zero(), Mat::Identity());
    return comp;
  }
  auto sum = [](const Point& p) { return std::accumulate(p.begin(), p.end(), 0.0f); };
  std::sort(pts.begin(), pts.end(), [&](const Point& a, const Point& b) { return sum(a) < sum(b); });
  const size_t n = pts.size(), gs = static_cast<size_t>(g);
  std::vector<double> resp(n * gs, 0.0);
  for (size_t i = 0; i < n; ++i) resp[i * gs + std::min(gs - 1, i * gs / n)] = 1.0;
  std::vector<Vec> mean(gs);
  std::vector<Mat> inv(gs);
  std::vector<double> lognorm(gs);
  for (int iter = 0; iter < 40; ++iter) {
    // M step.
    for (size_t k = 0; k < gs; ++k) {
      double w = 0;
      Vec m = Vec::Zero();
      for (size_t i = 0; i < n; ++i) {
        const double r = resp[i * gs + k];
        w += r;
        for (int d = 0; d < kDim; ++d) m(d) += r * pts[i][static_cast<size_t>(d)];
      }
      if (w < 1e-6) {  // an empty component: a wide one at the median
        Vec med;
        for (int d = 0; d < kDim; ++d) med(d) = pts[n / 2][static_cast<size_t>(d)];
        set(comp[k], 1e-6, med, Mat::Identity());
        mean[k] = med, inv[k] = Mat::Identity(), lognorm[k] = std::log(1e-6);
        continue;
      }
      m /= w;
      Mat cov = Mat::Zero();
      for (size_t i = 0; i < n; ++i) {
        Vec d;
        for (int r = 0; r < kDim; ++r) d(r) = pts[i][static_cast<size_t>(r)] - m(r);
        cov += resp[i * gs + k] * d * d.transpose();
      }
      cov = cov / w + kFloor * Mat::Identity();
      set(comp[k], w / static_cast<double>(n), m, cov);
      mean[k] = m, inv[k] = cov.inverse(), lognorm[k] = std::log(w / static_cast<double>(n)) - 0.5 * std::log(cov.determinant());
    }
    // E step.
    for (size_t i = 0; i < n; ++i) {
      double lp[16], best = -1e300;
      Vec x;
      for (int r = 0; r < kDim; ++r) x(r) = pts[i][static_cast<size_t>(r)];
      for (size_t k = 0; k < gs; ++k) {
        const Vec d = x - mean[k];
        lp[k] = lognorm[k] - 0.5 * d.dot(inv[k] * d);
        best = std::max(best, lp[k]);
      }
      double s = 0;
      for (size_t k = 0; k < gs; ++k) s += (lp[k] = std::exp(lp[k] - best));
      for (size_t k = 0; k < gs; ++k) resp[i * gs + k] = lp[k] / s;
    }
  }
  return comp;
}
}  // namespace

namespace {
// The median time from each click of click tracks at 80-160 bpm to the beat the model decodes nearest
// to it, negated: the offset that puts the model's beats on the onsets they hear.
double click_offset(const RhythmModel& model) {
  constexpr int kRate = 44100;
  std::vector<double> d;
  for (double bpm : {80.0, 100.0, 120.0, 140.0, 160.0}) {
    std::vector<float> s(static_cast<size_t>(20 * kRate), 0.0f);
    std::vector<double> clicks;
    for (double t = 0.5; t < 19.5; t += 60.0 / bpm) {
      clicks.push_back(t);
      const auto a = static_cast<size_t>(t * kRate);
      for (size_t i = 0; i < static_cast<size_t>(0.05 * kRate); ++i)
        s[a + i] += static_cast<float>(0.5 * std::exp(-static_cast<double>(i) / (0.01 * kRate)) *
                                       (std::sin(2 * std::numbers::pi * 1000 * i / kRate) + std::sin(2 * std::numbers::pi * 100 * i / kRate)));
    }
    RhythmModel uncorrected = model;
    uncorrected.set_offset_s(0);
    for (double b : track_bar_beats(flux_features_of_samples(s), uncorrected).beats) {
      if (b < 3.0) continue;
      double best = 1e9;
      for (double c : clicks)
        if (std::abs(b - c) < std::abs(best)) best = b - c;
      if (std::abs(best) < 0.1) d.push_back(best);
    }
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return -d[d.size() / 2];
}

// The beat-level part (RhythmModel::beat_change): each annotated beat's chord change from the beat
// before, measured as the decoder measures it (two windows of the beat's length in frames, from the frame
// where it begins), counted per kind and over all, one added to every bin.
std::vector<float> beat_change_shares(const std::vector<TrainingClip>& clips, const std::vector<std::vector<int>>& bar_len,
                                      const std::vector<RhythmModel::Meter>& meters, int kinds) {
  constexpr auto kBins = static_cast<size_t>(RhythmModel::kChangeBins);
  std::vector<std::vector<double>> change(static_cast<size_t>(kinds) + 1, std::vector<double>(kBins, 0.0));
  for (size_t ci = 0; ci < clips.size(); ++ci) {
    const TrainingClip& c = clips[ci];
    const auto& ch = c.features.chroma;
    if (ch.size() != c.features.frames.size() || ch.empty()) continue;
    std::vector<double> sums((ch.size() + 1) * 12, 0.0);  // sums[k * 12 + j]: frames before k
    for (size_t k = 0; k < ch.size(); ++k)
      for (size_t j = 0; j < 12; ++j) sums[(k + 1) * 12 + j] = sums[k * 12 + j] + ch[k][j];
    const auto at = [&](long k) { return &sums[static_cast<size_t>(k) * 12]; };
    const auto frame_at = [&](double s) { return static_cast<long>(std::ceil((s - c.features.time_offset) * c.features.frame_rate)); };
    for (size_t i = 0; i + 1 < c.beats.size(); ++i) {
      int kind = -1;
      for (const auto& m : meters)
        if (m.beats == bar_len[ci][i]) kind = m.kinds[static_cast<size_t>(c.beats[i].position - 1)];
      if (kind < 0) continue;
      const long t0 = frame_at(c.beats[i].time_s);
      const long p = std::lround((c.beats[i + 1].time_s - c.beats[i].time_s) * c.features.frame_rate);
      if (p < 2 || t0 - p < 0 || t0 + p > static_cast<long>(ch.size())) continue;
      const double d = BeatChange::distance_of_sums(at(t0 + p), at(t0), at(t0 - p));
      if (std::isnan(d)) continue;
      const auto bin = static_cast<size_t>(RhythmModel::change_bin(d));
      ++change[static_cast<size_t>(kind)][bin];
      ++change.back()[bin];
    }
  }
  std::vector<float> shares;
  for (const auto& v : change) {
    const double n = std::accumulate(v.begin(), v.end(), 0.0);
    for (double k : v) shares.push_back(static_cast<float>((k + 1) / (n + static_cast<double>(kBins))));
  }
  return shares;
}
}  // namespace

RhythmModel train_rhythm_model(const std::vector<TrainingClip>& clips, const RhythmTraining& how) {
  const int cells = how.cells, components = how.components;
  if (cells < 2 || cells > 64 || components < 1 || components > 16) throw InputError("rhythm model: cells 2-64, components 1-16");
  // The bar length of every annotated beat: the beats from its bar's downbeat to the next (0: unknown).
  std::vector<std::vector<int>> bar_len(clips.size());
  std::map<int, int> bars;
  for (size_t c = 0; c < clips.size(); ++c) {
    const auto& b = clips[c].beats;
    bar_len[c].assign(b.size(), 0);
    size_t start = b.size();
    for (size_t i = 0; i <= b.size(); ++i) {
      if (i < b.size() && b[i].position != 1) continue;
      if (start < i) {
        const int len = static_cast<int>(i - start);
        bool regular = i < b.size();  // the last bar may be cut short
        for (size_t k = start; k < i; ++k) regular = regular && b[k].position == static_cast<int>(k - start) + 1;
        if (regular) {
          for (size_t k = start; k < i; ++k) bar_len[c][k] = len;
          ++bars[len];
        }
      }
      start = i;
    }
  }
  // A meter with too few bars to learn from is left out: borrowing another meter's kinds, or pooled
  // ones, gave a hypothesis that fits any music loosely and took songs from the meters that fit them.
  std::vector<RhythmModel::Meter> meters;
  int kinds = 0;
  for (int m : how.meters) {
    if (m <= 0 || bars[m] < how.min_bars) continue;
    RhythmModel::Meter meter{m, {}};
    for (int k = 0; k < m; ++k) meter.kinds.push_back(kinds + k);
    kinds += m;
    meters.push_back(std::move(meter));
  }
  if (meters.empty()) throw InputError("rhythm model: no meter has " + std::to_string(how.min_bars) + " annotated bars in these clips");
  std::vector<std::vector<Point>> data(static_cast<size_t>(kinds * cells));
  for (size_t ci = 0; ci < clips.size(); ++ci) {
    const TrainingClip& c = clips[ci];
    const auto& b = c.beats;
    size_t i = 0;
    for (size_t k = 0; k < c.features.frames.size(); ++k) {
      const double t = c.features.frame_time(k);
      while (i + 1 < b.size() && b[i + 1].time_s <= t) ++i;
      if (i + 1 >= b.size() || t < b[i].time_s) continue;
      const double len = b[i + 1].time_s - b[i].time_s;
      if (len <= 0 || len > 60.0 / 40) continue;  // a gap in the annotation, not a beat
      const int cell = std::min(cells - 1, static_cast<int>((t - b[i].time_s) / len * cells));
      for (const auto& m : meters)
        if (m.beats == bar_len[ci][i])
          data[static_cast<size_t>(m.kinds[static_cast<size_t>(b[i].position - 1)] * cells + cell)].push_back(c.features.frames[k]);
    }
  }
  std::vector<RhythmModel::Component> params;
  for (auto& d : data) {
    const auto m = fit_mixture(std::move(d), components);
    params.insert(params.end(), m.begin(), m.end());
  }
  std::vector<float> shares;
  if (how.beat_change) shares = beat_change_shares(clips, bar_len, meters, kinds);
  RhythmModel model(cells, components, std::move(meters), std::move(params));
  model.set_beat_change(std::move(shares));
  model.set_offset_s(click_offset(model));
  return model;
}

}  // namespace d2m
