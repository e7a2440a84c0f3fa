// Measures a generated dance against the music: BAS (the AIST++/Bailando beat-alignment score), the share
// of music beats with a motion keyframe within 50 ms, joint acceleration at seams against the source
// clips, joint acceleration over every frame (99th and 99.9th percentiles, against the source clips': a jump
// anywhere shows), foot skating against the source clips, and the Spearman correlation of segment
// intensities. Prints one JSON object. A live recording has no report: pass a file holding {"segments": []}.
// Usage: dance_metrics DANCE.bvh BEATS REPORT.json [SOURCE_DIR_OR_DB [FPS]]
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "offline/formats/bvh_reader.hpp"
#include "offline/motion/motion_analysis.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/dsp/smoothing.hpp"

using namespace d2m;

namespace {

std::vector<std::vector<Eigen::Vector3d>> positions_of(const MotionClip& m) {
  std::vector<std::vector<Eigen::Vector3d>> out(static_cast<size_t>(m.frames));
  std::vector<Eigen::Quaterniond> rot;
  for (int f = 0; f < m.frames; ++f) forward_kinematics(m.skeleton, m.pose(f), out[static_cast<size_t>(f)], rot);
  return out;
}

// Per-frame joint acceleration magnitudes (in skeleton sizes per s^2), all joints.
std::vector<double> accelerations(const std::vector<std::vector<Eigen::Vector3d>>& p, double fps, double size, int f) {
  std::vector<double> a;
  if (f < 1 || f + 1 >= static_cast<int>(p.size())) return a;
  for (size_t j = 0; j < p[0].size(); ++j)
    a.push_back(((p[f + 1][j] - 2 * p[f][j] + p[f - 1][j]) * fps * fps / size).norm());
  return a;
}

// Foot skating: mean horizontal speed (skeleton sizes per second) of foot joints while in contact, contact
// meaning within 2 % of the skeleton's size of the lowest point the foot reaches in the clip and moving
// vertically slower than 0.2 sizes per second.
double foot_skating(const MotionClip& m, const std::vector<std::vector<Eigen::Vector3d>>& p, double size) {
  std::vector<size_t> feet;
  for (size_t j = 0; j < m.skeleton.joints.size(); ++j) {
    std::string n = m.skeleton.joints[j].name;
    for (auto& ch : n) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (n.find("foot") != std::string::npos || n.find("toe") != std::string::npos) feet.push_back(j);
  }
  double sum = 0;
  long count = 0;
  const double fps = m.fps();
  for (size_t j : feet) {
    double floor_y = 1e300;
    for (const auto& frame : p) floor_y = std::min(floor_y, frame[j].y());
    for (size_t f = 1; f < p.size(); ++f) {
      const Eigen::Vector3d v = (p[f][j] - p[f - 1][j]) * fps / size;
      if ((p[f][j].y() - floor_y) / size < 0.02 && std::abs(v.y()) < 0.2) {
        sum += std::hypot(v.x(), v.z());
        ++count;
      }
    }
  }
  return count ? sum / static_cast<double>(count) : 0.0;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

double spearman(const std::vector<double>& x, const std::vector<double>& y) {
  auto rank = [](const std::vector<double>& v) {
    std::vector<size_t> i(v.size());
    for (size_t k = 0; k < i.size(); ++k) i[k] = k;
    std::sort(i.begin(), i.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
    std::vector<double> r(v.size());
    for (size_t k = 0; k < i.size(); ++k) r[i[k]] = static_cast<double>(k);
    return r;
  };
  if (x.size() < 3) return 0;
  const auto rx = rank(x), ry = rank(y);
  double mx = 0, my = 0;
  for (size_t k = 0; k < rx.size(); ++k) mx += rx[k], my += ry[k];
  mx /= rx.size(), my /= ry.size();
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t k = 0; k < rx.size(); ++k) sxy += (rx[k] - mx) * (ry[k] - my), sxx += (rx[k] - mx) * (rx[k] - mx), syy += (ry[k] - my) * (ry[k] - my);
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: dance_metrics DANCE.bvh BEATS REPORT.json [SOURCE [FPS]]\n");
    return 2;
  }
  const MotionClip dance = read_bvh_file(argv[1]);
  const double fps = dance.fps();
  std::vector<double> beats;
  {
    std::ifstream in(argv[2]);
    std::string line;
    while (std::getline(in, line))
      if (!line.empty() && line[0] != '#') beats.push_back(std::stod(line));
  }
  std::ifstream rin(argv[3]);
  const auto report = nlohmann::json::parse(rin);
  const double size = std::max(1e-6, dance.skeleton.rest_height());
  const auto pos = positions_of(dance);
  const int n = dance.frames;

  // BAS: mean joint speed at 60 fps, Gaussian sigma 5 frames, minima are motion beats.
  std::vector<double> speed(static_cast<size_t>(n), 0.0);
  for (int f = 1; f < n; ++f) {
    double s = 0;
    for (size_t j = 0; j < pos[0].size(); ++j) s += (pos[f][j] - pos[f - 1][j]).norm();
    speed[static_cast<size_t>(f)] = s / pos[0].size() * fps;
  }
  speed[0] = n > 1 ? speed[1] : 0;
  const double to60 = 60.0 / fps;
  const auto sm = gaussian_smooth(speed, 5.0 / to60);
  std::vector<double> motion_beats;
  for (int f = 1; f + 1 < n; ++f)
    if (sm[f] < sm[f - 1] && sm[f] <= sm[f + 1]) motion_beats.push_back(f / fps);
  double bas = 0;
  int counted = 0;
  for (double b : beats) {
    if (b > dance.duration_s()) continue;
    double d = 1e9;
    for (double m : motion_beats) d = std::min(d, std::abs(m - b) * 60.0);
    bas += std::exp(-d * d / 18.0);
    ++counted;
  }
  bas = counted ? bas / counted : 0;

  // Keyframes of the dance as the motion analysis finds them, against the music's beats.
  const auto analysis = analyze_motion(dance, fps);
  int near = 0;
  for (double b : beats) {
    if (b > dance.duration_s()) continue;
    for (int k : analysis.keyframes)
      if (std::abs(k / fps - b) <= 0.05) {
        ++near;
        break;
      }
  }
  const double share = counted ? static_cast<double>(near) / counted : 0;

  // Seams: acceleration within +-5 frames of each seam, against the source clips' own.
  std::vector<double> seam_acc;
  std::vector<double> seg_music, seg_motion;
  for (const auto& seg : report["segments"]) {
    for (const auto& p : seg["pieces"])
      if (p["seam"].get<bool>()) {
        const int f0 = static_cast<int>(std::lround(p["music_s"][0].get<double>() * fps));
        for (int f = f0 - 5; f <= f0 + 5; ++f) {
          const auto a = accelerations(pos, fps, size, f);
          seam_acc.insert(seam_acc.end(), a.begin(), a.end());
        }
      }
    if (seg.contains("intensity_db")) {
      const int a = static_cast<int>(seg["start_s"].get<double>() * fps), b = std::min(n, static_cast<int>(seg["end_s"].get<double>() * fps));
      double w = 0;
      for (int f = a; f < b; ++f) w += analysis.effort[static_cast<size_t>(f)];
      if (b > a) seg_music.push_back(seg["intensity_db"].get<double>()), seg_motion.push_back(w / (b - a));
    }
  }
  // Every frame: a jump anywhere (a live replan, a seam the report does not list) shows in the top 0.1 %.
  std::vector<double> all_acc;
  for (int f = 1; f + 1 < n; ++f) {
    const auto a = accelerations(pos, fps, size, f);
    all_acc.insert(all_acc.end(), a.begin(), a.end());
  }
  double source_p99 = 0, source_p999 = 0, source_skating = 0;
  if (argc >= 5) {
    LibrarySources src;
    src.paths = {argv[4]};
    if (argc >= 6) src.fps = std::atof(argv[5]);
    std::vector<double> acc;
    int clips = 0;
    for (const auto& in : load_clips(src)) {
      const auto p = positions_of(in.clip);
      source_skating += foot_skating(in.clip, p, size);
      ++clips;
      for (int f = 0; f < in.clip.frames; f += 3) {
        const auto a = accelerations(p, in.clip.fps(), size, f);
        acc.insert(acc.end(), a.begin(), a.end());
      }
    }
    source_p99 = percentile(acc, 0.99);
    source_p999 = percentile(acc, 0.999);
    source_skating /= std::max(1, clips);
  }
  nlohmann::ordered_json out = {{"bas", bas},
                                {"beats_with_keyframe_50ms", share},
                                {"seam_accel_p99", percentile(seam_acc, 0.99)},
                                {"source_accel_p99", source_p99},
                                {"accel_p99", percentile(all_acc, 0.99)},
                                {"accel_p999", percentile(all_acc, 0.999)},
                                {"source_accel_p999", source_p999},
                                {"intensity_spearman", spearman(seg_music, seg_motion)},
                                {"foot_skating", foot_skating(dance, pos, size)},
                                {"source_foot_skating", source_skating},
                                {"segments", seg_music.size()}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
