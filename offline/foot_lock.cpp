#include "foot_lock.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "rt/humanoid_map.hpp"
#include "rt/pose.hpp"

namespace d2m {
namespace {

struct Leg {
  int hip, knee, ankle;
};

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// Moves the ankle of `leg` to `target` by rotating the hip and the knee, keeping the knee in the plane it
// bends in now and the foot's world orientation. `g` and `r` are the pose's global positions/rotations.
void two_bone_ik(const Skeleton& s, const Leg& leg, const Eigen::Vector3d& target, const std::vector<Eigen::Vector3d>& g,
                 const std::vector<Eigen::Quaterniond>& r, Pose& pose) {
  const auto H = g[static_cast<size_t>(leg.hip)], K = g[static_cast<size_t>(leg.knee)], A = g[static_cast<size_t>(leg.ankle)];
  const double a = (K - H).norm(), b = (A - K).norm();
  if (a < 1e-9 || b < 1e-9) return;
  Eigen::Vector3d to = target - H;
  double d = to.norm();
  if (d < 1e-9) return;
  d = std::clamp(d, std::abs(a - b) + 1e-6, a + b - 1e-6);
  const Eigen::Vector3d u = to.normalized();
  Eigen::Vector3d pole = (K - H) - (K - H).dot(u) * u;  // where the knee points now
  if (pole.norm() < 1e-9) pole = (r[static_cast<size_t>(leg.hip)] * Eigen::Vector3d::UnitZ()) - u.dot(r[static_cast<size_t>(leg.hip)] * Eigen::Vector3d::UnitZ()) * u;
  pole.normalize();
  const double x = (a * a - b * b + d * d) / (2 * d);
  const Eigen::Vector3d K2 = H + x * u + std::sqrt(std::max(0.0, a * a - x * x)) * pole;
  const Eigen::Vector3d T2 = H + d * u;
  const Eigen::Quaterniond R1 = Eigen::Quaterniond::FromTwoVectors(K - H, K2 - H);
  const Eigen::Vector3d A1 = H + R1 * (A - H);
  const Eigen::Quaterniond R2 = Eigen::Quaterniond::FromTwoVectors(A1 - K2, T2 - K2);
  const auto hip = static_cast<size_t>(leg.hip), knee = static_cast<size_t>(leg.knee), ankle = static_cast<size_t>(leg.ankle);
  const int hp = s.joints[hip].parent;
  const Eigen::Quaterniond parent = hp >= 0 ? r[static_cast<size_t>(hp)] : Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond g_hip = R1 * r[hip], g_knee = R2 * R1 * r[knee];
  pose.rotation[hip] = (parent.conjugate() * g_hip).normalized();
  pose.rotation[knee] = (g_hip.conjugate() * g_knee).normalized();
  pose.rotation[ankle] = (g_knee.conjugate() * r[ankle]).normalized();  // the foot keeps its orientation
}

}  // namespace

FootLockReport lock_feet(MotionClip& m, const FootLockOptions& o) {
  FootLockReport rep;
  const Skeleton& s = m.skeleton;
  if (m.frames < 3) return rep;
  const auto names = unity_humanoid_names(s);
  auto find = [&](const char* n) {
    for (size_t j = 0; j < names.size(); ++j)
      if (names[j] == n) return static_cast<int>(j);
    return -1;
  };
  std::vector<Leg> legs;
  for (const char* side : {"Left", "Right"}) {
    const int hip = find((std::string(side) + "UpperLeg").c_str()), knee = find((std::string(side) + "LowerLeg").c_str()),
              ankle = find((std::string(side) + "Foot").c_str());
    if (hip >= 0 && knee >= 0 && ankle >= 0 && s.joints[static_cast<size_t>(ankle)].parent == knee && s.joints[static_cast<size_t>(knee)].parent == hip)
      legs.push_back({hip, knee, ankle});
  }
  rep.legs = static_cast<int>(legs.size());
  if (legs.empty()) return rep;
  const double size = std::max(1e-9, s.rest_height()), fps = m.fps();
  const auto nf = static_cast<size_t>(m.frames);
  std::vector<Pose> poses(nf);
  std::vector<std::vector<Eigen::Vector3d>> g(nf);
  std::vector<std::vector<Eigen::Quaterniond>> r(nf);
  for (size_t f = 0; f < nf; ++f) {
    channels_to_pose(s, m.frame(static_cast<int>(f)), poses[f]);
    forward_kinematics(s, poses[f], g[f], r[f]);
  }
  // Per leg: contact frames, grouped into intervals, each pinned at its mean floor position.
  std::vector<std::vector<double>> weight(legs.size(), std::vector<double>(nf, 0.0));
  std::vector<std::vector<Eigen::Vector3d>> target(legs.size(), std::vector<Eigen::Vector3d>(nf, Eigen::Vector3d::Zero()));
  double corr_sum = 0;
  long corr_n = 0;
  for (size_t l = 0; l < legs.size(); ++l) {
    const auto an = static_cast<size_t>(legs[l].ankle);
    double low = 1e300;
    for (size_t f = 0; f < nf; ++f) low = std::min(low, g[f][an].y());
    std::vector<char> contact(nf, 0);
    for (size_t f = 1; f + 1 < nf; ++f) {
      const Eigen::Vector3d v = (g[f + 1][an] - g[f - 1][an]) * (0.5 * fps / size);
      contact[f] = (g[f][an].y() - low) / size < o.max_height && std::abs(v.y()) < o.max_vertical && std::hypot(v.x(), v.z()) < o.max_horizontal;
    }
    const int fade = std::max(1, static_cast<int>(std::lround(o.fade_s * fps)));
    for (size_t a = 0; a < nf;) {
      if (!contact[a]) {
        ++a;
        continue;
      }
      size_t b = a;
      while (b + 1 < nf && contact[b + 1]) ++b;
      if ((b - a + 1) / fps >= o.min_contact_s) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (size_t f = a; f <= b; ++f) mean += g[f][an];
        mean /= static_cast<double>(b - a + 1);
        ++rep.contacts;
        const long lo = static_cast<long>(a) - fade, hi = static_cast<long>(b) + fade;
        for (long f = std::max(0L, lo); f <= std::min(static_cast<long>(nf) - 1, hi); ++f) {
          const double w = f < static_cast<long>(a) ? smoothstep(static_cast<double>(f - lo) / fade)
                           : f > static_cast<long>(b) ? smoothstep(static_cast<double>(hi - f) / fade) : 1.0;
          if (w > weight[l][static_cast<size_t>(f)]) weight[l][static_cast<size_t>(f)] = w, target[l][static_cast<size_t>(f)] = mean;
        }
      }
      a = b + 1;
    }
    for (size_t f = 0; f < nf; ++f) {
      const double w = weight[l][f];
      if (w <= 0) continue;
      const Eigen::Vector3d cur = g[f][an];
      const Eigen::Vector3d want(cur.x() + w * (target[l][f].x() - cur.x()), cur.y(), cur.z() + w * (target[l][f].z() - cur.z()));
      corr_sum += std::hypot(want.x() - cur.x(), want.z() - cur.z()) / size, ++corr_n;
      two_bone_ik(s, legs[l], want, g[f], r[f], poses[f]);
      forward_kinematics(s, poses[f], g[f], r[f]);  // the other leg sees this leg's result (same hips)
    }
  }
  rep.mean_correction = corr_n ? corr_sum / static_cast<double>(corr_n) : 0.0;
  std::vector<double> prev(static_cast<size_t>(s.channel_count));
  for (size_t f = 0; f < nf; ++f) {
    if (f) std::copy(m.frame(static_cast<int>(f - 1)), m.frame(static_cast<int>(f - 1)) + s.channel_count, prev.begin());
    pose_to_channels(s, poses[f], f ? prev.data() : nullptr, m.frame(static_cast<int>(f)));
  }
  return rep;
}

}  // namespace d2m
