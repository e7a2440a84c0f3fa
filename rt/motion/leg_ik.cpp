#include "leg_ik.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "humanoid_map.hpp"

namespace d2m {

std::vector<Leg> find_legs(const Skeleton& s) {
  const auto names = unity_humanoid_names(s);
  auto find = [&](const std::string& n) {
    for (size_t j = 0; j < names.size(); ++j)
      if (names[j] == n) return static_cast<int>(j);
    return -1;
  };
  std::vector<Leg> legs;
  for (const std::string side : {"Left", "Right"}) {
    const Leg l{find(side + "UpperLeg"), find(side + "LowerLeg"), find(side + "Foot")};
    if (l.hip >= 0 && l.knee >= 0 && l.ankle >= 0 && s.joints[static_cast<size_t>(l.ankle)].parent == l.knee &&
        s.joints[static_cast<size_t>(l.knee)].parent == l.hip)
      legs.push_back(l);
  }
  return legs;
}

std::vector<std::pair<size_t, size_t>> planted_intervals(const std::vector<Eigen::Vector3d>& ankle, double fps, double size,
                                                         const ContactTest& t) {
  const size_t nf = ankle.size();
  double low = 1e300;
  for (const auto& p : ankle) low = std::min(low, p.y());
  std::vector<char> on(nf, 0);
  for (size_t f = 1; f + 1 < nf; ++f) {
    const Eigen::Vector3d v = (ankle[f + 1] - ankle[f - 1]) * (0.5 * fps / size);
    on[f] = (ankle[f].y() - low) / size < t.max_height && std::abs(v.y()) < t.max_vertical && std::hypot(v.x(), v.z()) < t.max_horizontal;
  }
  std::vector<std::pair<size_t, size_t>> out;
  for (size_t a = 0; a < nf;) {
    if (!on[a]) {
      ++a;
      continue;
    }
    size_t b = a;
    while (b + 1 < nf && on[b + 1]) ++b;
    if ((b - a + 1) / fps >= t.min_contact_s - 1e-9) out.push_back({a, b});
    a = b + 1;
  }
  return out;
}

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

}  // namespace d2m
