#include "motion_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "joint_weights.hpp"
#include "rt/dsp/smoothing.hpp"
#include "rt/motion/rotation.hpp"

namespace d2m {

std::vector<float> joint_angular_speeds(const MotionClip& clip, double fps, double max_rad_s, double sigma_frames) {
  const size_t nj = clip.skeleton.joints.size();
  const int n = clip.frames;
  std::vector<float> speeds(static_cast<size_t>(n) * nj, 0.0f);
  if (n < 2) return speeds;
  std::vector<Pose> poses(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) channels_to_pose(clip.skeleton, clip.frame(f), poses[static_cast<size_t>(f)]);
  // Angular velocity vectors (local axis times rad/s) by central differences of quaternions.
  std::vector<double> wx(static_cast<size_t>(n)), wy(wx.size()), wz(wx.size());
  for (size_t j = 0; j < nj; ++j) {
    for (int f = 0; f < n; ++f) {
      const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
      const double dt = (b - a) / fps;
      Eigen::Quaterniond d = poses[static_cast<size_t>(a)].rotation[j].conjugate() * poses[static_cast<size_t>(b)].rotation[j];
      if (d.w() < 0) d.coeffs() = -d.coeffs();
      const double sn = d.vec().norm();
      const double angle = 2.0 * std::atan2(sn, d.w());
      Eigen::Vector3d w = sn > 1e-12 ? Eigen::Vector3d(d.vec() / sn * (angle / dt)) : Eigen::Vector3d(d.vec() * (2.0 / dt));
      if (w.norm() > max_rad_s) w *= max_rad_s / w.norm();  // a glitch, not motion
      wx[static_cast<size_t>(f)] = w.x(), wy[static_cast<size_t>(f)] = w.y(), wz[static_cast<size_t>(f)] = w.z();
    }
    // Smoothing the vectors, not their lengths, averages capture jitter away instead of adding it up.
    const auto sx = gaussian_smooth(wx, sigma_frames), sy = gaussian_smooth(wy, sigma_frames), sz = gaussian_smooth(wz, sigma_frames);
    for (int f = 0; f < n; ++f) {
      const auto i = static_cast<size_t>(f);
      speeds[i * nj + j] = static_cast<float>(std::sqrt(sx[i] * sx[i] + sy[i] * sy[i] + sz[i] * sz[i]));
    }
  }
  return speeds;
}

std::vector<int> find_minima(const std::vector<double>& w, int min_separation, double min_prominence) {
  const int n = static_cast<int>(w.size());
  struct Cand {
    int frame;
    double depth;
  };
  std::vector<Cand> cands;
  for (int i = 1; i + 1 < n; ++i) {
    // A plateau counts once, at its left edge.
    if (!(w[i] < w[i - 1] && w[i] <= w[i + 1])) continue;
    int plateau_end = i;
    while (plateau_end + 1 < n && w[plateau_end + 1] == w[i]) ++plateau_end;
    if (plateau_end + 1 >= n) continue;  // an edge, not a minimum
    // Prominence: walk each way until W falls below this minimum; the lower of the two peaks passed
    // decides how deep the valley is.
    double left_peak = w[i], right_peak = w[i];
    for (int t = i - 1; t >= 0 && w[t] >= w[i]; --t) left_peak = std::max(left_peak, w[t]);
    for (int t = plateau_end + 1; t < n && w[t] >= w[i]; ++t) right_peak = std::max(right_peak, w[t]);
    const double depth = std::min(left_peak, right_peak) - w[i];
    if (depth >= min_prominence) cands.push_back({(i + plateau_end) / 2, depth});
  }
  // Deepest stops first; shallower ones within the separation of a kept stop are dropped.
  std::vector<Cand> order = cands;
  std::sort(order.begin(), order.end(), [](const Cand& a, const Cand& b) { return a.depth > b.depth; });
  std::vector<int> kept;
  std::vector<char> taken(static_cast<size_t>(n), 0);
  for (const auto& c : order) {
    bool clash = false;
    for (int d = -min_separation + 1; d < min_separation && !clash; ++d) {
      const int t = c.frame + d;
      if (t >= 0 && t < n && taken[static_cast<size_t>(t)]) clash = true;
    }
    if (clash) continue;
    taken[static_cast<size_t>(c.frame)] = 1;
    kept.push_back(c.frame);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

MotionAnalysis analyze_motion(const MotionClip& clip, double fps, const MotionAnalysisParams& p) {
  auto speeds = joint_angular_speeds(clip, fps, p.max_joint_rad_s, p.vector_smoothing_frames);
  auto weights = joint_weights(clip.skeleton, speeds, clip.frames, p.dead_joint_rad_s);
  return analyze_motion(std::move(speeds), std::move(weights), clip.frames, clip.skeleton.joints.size(), fps, p);
}

MotionAnalysis analyze_motion(std::vector<float> speeds, std::vector<double> weights, int frames, size_t nj,
                              double fps, const MotionAnalysisParams& p) {
  MotionAnalysis a;
  a.speeds = std::move(speeds);
  a.weights = std::move(weights);
  std::vector<double> raw(static_cast<size_t>(frames), 0.0);
  for (int f = 0; f < frames; ++f) {
    double s = 0.0;
    for (size_t j = 0; j < nj; ++j) s += a.weights[j] * a.speeds[static_cast<size_t>(f) * nj + j];
    raw[static_cast<size_t>(f)] = s;
  }
  a.effort = gaussian_smooth(raw, p.smoothing_s * fps);
  std::vector<double> sorted = a.effort;
  double median = 0.0;
  if (!sorted.empty()) {
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    median = sorted[sorted.size() / 2];
  }
  const int sep = std::max(1, static_cast<int>(std::lround(p.min_separation_s * fps)));
  a.keyframes = find_minima(a.effort, sep, std::max(1e-9, p.min_prominence * median));
  // The smoothed curve finds the stops; where exactly a stop falls is read off the W of merely
  // vector-smoothed speeds, because smoothing W pulls a minimum between a slow and a fast move towards
  // the slow side.
  const std::vector<double>& fine = raw;
  const int reach = std::max(1, static_cast<int>(std::lround(1.5 * p.smoothing_s * fps)));
  for (int& k : a.keyframes) {
    int best = k;
    for (int t = std::max(0, k - reach); t <= std::min(frames - 1, k + reach); ++t)
      if (fine[static_cast<size_t>(t)] < fine[static_cast<size_t>(best)]) best = t;
    k = best;
  }
  std::sort(a.keyframes.begin(), a.keyframes.end());
  a.keyframes.erase(std::unique(a.keyframes.begin(), a.keyframes.end()), a.keyframes.end());
  for (size_t k = 0; k + 1 < a.keyframes.size(); ++k) {
    const auto b = a.effort.begin();
    const double sum = std::accumulate(b + a.keyframes[k], b + a.keyframes[k + 1], 0.0);
    a.intensity.push_back(sum / (a.keyframes[k + 1] - a.keyframes[k]));
  }
  return a;
}

}  // namespace d2m
