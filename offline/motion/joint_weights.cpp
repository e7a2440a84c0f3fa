#include "joint_weights.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "rt/motion/skeleton.hpp"

namespace d2m {
namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool has(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

}  // namespace

double body_part_weight(const Skeleton& s, int joint) {
  const Joint& j = s.joints[static_cast<size_t>(joint)];
  if (std::none_of(j.channels.begin(), j.channels.end(), is_rotation)) return 0.0;
  const std::string n = lower(j.name);
  // Fingers, face and helper bones: not dance, and mostly not captured.
  for (const char* z : {"thumb", "index", "pinky", "finger", "eye", "jaw", "tongue", "teeth", "facial", "twist",
                        "share", "breast", "nub", "bigtoe", "midtoe", "ringtoe"})
    if (has(n, z)) return 0.0;
  if ((has(n, "mid") || has(n, "ring")) && std::isdigit(static_cast<unsigned char>(n.back()))) return 0.0;
  if (joint == 0) return 0.5;  // the root's rotation: turning counts, but less than limbs
  for (const char* h : {"head", "hand", "foot", "toe", "collar", "clavicle", "pelvis", "root"})
    if (has(n, h)) return 0.5;
  if (has(n, "shoulder") && !has(n, "upper")) return 0.5;  // Bandai/Mixamo "Shoulder" is the clavicle
  return 1.0;
}

std::vector<double> joint_weights(const Skeleton& s, const std::vector<float>& speeds, int frames, double dead_rad_s) {
  const size_t nj = s.joints.size();
  std::vector<double> w(nj, 0.0);
  for (size_t j = 0; j < nj; ++j) {
    double ss = 0.0;
    for (int f = 0; f < frames; ++f) {
      const double v = speeds[static_cast<size_t>(f) * nj + j];
      ss += v * v;
    }
    const double rms = frames > 0 ? std::sqrt(ss / frames) : 0.0;
    w[j] = rms < dead_rad_s ? 0.0 : body_part_weight(s, static_cast<int>(j));
  }
  return w;
}

}  // namespace d2m
