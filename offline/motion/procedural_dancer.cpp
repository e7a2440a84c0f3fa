#include "procedural_dancer.hpp"

#include <cmath>
#include <random>
#include <string>

#include "rt/motion/rotation.hpp"

namespace d2m {
namespace {

const std::vector<Channel> kRot = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};

enum J : int {
  Hips, Spine, Chest, Neck, Head, LCollar, LUpArm, LLowArm, LHand, RCollar, RUpArm, RLowArm, RHand,
  LUpLeg, LLeg, LFoot, LToe, RUpLeg, RLeg, RFoot, RToe, kJoints
};

// A key pose: Euler angles (degrees, applied Z then X then Y like the channels) per joint and a root offset.
struct KeyPose {
  Eigen::Vector3d root{0, 0, 0};  // cm, added to the rest hip position
  Eigen::Vector3d angle[kJoints];
  KeyPose() {
    for (auto& a : angle) a.setZero();
  }
};

// Arms hang at the sides from the T-pose rest, elbows slightly bent.
KeyPose neutral() {
  KeyPose p;
  p.angle[LUpArm] = {-75, 0, 0};
  p.angle[RUpArm] = {75, 0, 0};
  p.angle[LLowArm] = {0, 0, -10};
  p.angle[RLowArm] = {0, 0, 10};
  return p;
}

// Move primitives: pose for beat i (of a cycle), scaled by energy e in (0, 1].
using Move = KeyPose (*)(int i, double e);

KeyPose step_touch(int i, double e) {
  KeyPose p = neutral();
  const double s = (i % 2) ? 1.0 : -1.0;
  p.root = {8.0 * e * s, -3.0 * e, 0};
  p.angle[Hips] = {4 * e * s, 0, 10 * e * s};
  p.angle[Chest] = {-3 * e * s, 0, -8 * e * s};
  p.angle[LUpLeg] = {-6 * e * s, s < 0 ? -20 * e : 0, 0};
  p.angle[LLeg] = {0, s < 0 ? 30 * e : 5, 0};
  p.angle[RUpLeg] = {-6 * e * s, s > 0 ? -20 * e : 0, 0};
  p.angle[RLeg] = {0, s > 0 ? 30 * e : 5, 0};
  p.angle[LUpArm] = {-70, 35 * e * s, 0};
  p.angle[RUpArm] = {70, -35 * e * s, 0};
  p.angle[LLowArm] = {0, 0, -60 * e};
  p.angle[RLowArm] = {0, 0, 60 * e};
  p.angle[Head] = {5 * e * s, 0, 0};
  return p;
}

KeyPose arm_pump(int i, double e) {
  KeyPose p = neutral();
  const int ph = i % 4;
  const bool up = ph == 0 || ph == 2;
  const bool left = ph < 2;
  p.root = {0, up ? 0.0 : -5.0 * e, 0};
  if (up) {
    (left ? p.angle[LUpArm] : p.angle[RUpArm]) = {left ? 60 * e : -60 * e, 0, 0};
    (left ? p.angle[LLowArm] : p.angle[RLowArm]) = {0, 0, left ? -20.0 : 20.0};
  } else {
    p.angle[LUpArm] = {-40, -30 * e, 0};
    p.angle[RUpArm] = {40, -30 * e, 0};
    p.angle[LLowArm] = {0, 0, -90 * e};
    p.angle[RLowArm] = {0, 0, 90 * e};
  }
  p.angle[LLeg] = {0, up ? 5 : 25 * e, 0};
  p.angle[RLeg] = {0, up ? 5 : 25 * e, 0};
  p.angle[LUpLeg] = {0, up ? 0 : -15 * e, 0};
  p.angle[RUpLeg] = {0, up ? 0 : -15 * e, 0};
  p.angle[Chest] = {left ? 6 * e : -6 * e, up ? -5 : 8 * e, 0};
  p.angle[Head] = {0, up ? -10 * e : 10 * e, 0};
  return p;
}

KeyPose twist(int i, double e) {
  KeyPose p = neutral();
  const double s = (i % 2) ? 1.0 : -1.0;
  p.root = {0, -4.0 * e, 0};
  p.angle[Hips] = {0, 0, 25 * e * s};
  p.angle[Spine] = {0, 0, -10 * e * s};
  p.angle[Chest] = {0, 0, -15 * e * s};
  p.angle[LUpLeg] = {0, -10 * e, -20 * e * s};
  p.angle[RUpLeg] = {0, -10 * e, -20 * e * s};
  p.angle[LLeg] = {0, 20 * e, 0};
  p.angle[RLeg] = {0, 20 * e, 0};
  p.angle[LUpArm] = {-45, 0, 30 * e * s};
  p.angle[RUpArm] = {45, 0, 30 * e * s};
  p.angle[LLowArm] = {0, 0, -70 * e};
  p.angle[RLowArm] = {0, 0, 70 * e};
  return p;
}

KeyPose clap(int i, double e) {
  KeyPose p = neutral();
  const bool together = i % 2 == 0;
  p.root = {0, together ? -4.0 * e : 0.0, 0};
  if (together) {
    p.angle[LUpArm] = {-20, 0, -70 * e};
    p.angle[RUpArm] = {20, 0, 70 * e};
    p.angle[LLowArm] = {0, 0, -30 * e};
    p.angle[RLowArm] = {0, 0, 30 * e};
  } else {
    p.angle[LUpArm] = {-10 + 30 * e, 0, 10};
    p.angle[RUpArm] = {10 - 30 * e, 0, -10};
  }
  p.angle[Chest] = {0, together ? 10 * e : -6 * e, 0};
  p.angle[Head] = {0, together ? 12 * e : -8 * e, 0};
  p.angle[LLeg] = {0, together ? 20 * e : 5, 0};
  p.angle[RLeg] = {0, together ? 20 * e : 5, 0};
  return p;
}

KeyPose kick(int i, double e) {
  KeyPose p = neutral();
  const int ph = i % 4;
  const bool kicking = ph == 1 || ph == 3;
  const bool left = ph == 1;
  p.root = {left ? -4.0 * e : 4.0 * e, kicking ? 2.0 * e : -4.0 * e, 0};
  if (kicking) {
    (left ? p.angle[LUpLeg] : p.angle[RUpLeg]) = {0, -55 * e, 0};
    (left ? p.angle[LLeg] : p.angle[RLeg]) = {0, 10, 0};
    p.angle[LUpArm] = {-50, left ? 30 * e : -30 * e, 0};
    p.angle[RUpArm] = {50, left ? -30 * e : 30 * e, 0};
  } else {
    p.angle[LLeg] = {0, 25 * e, 0};
    p.angle[RLeg] = {0, 25 * e, 0};
    p.angle[LUpLeg] = {0, -15 * e, 0};
    p.angle[RUpLeg] = {0, -15 * e, 0};
    p.angle[LLowArm] = {0, 0, -80 * e};
    p.angle[RLowArm] = {0, 0, 80 * e};
  }
  p.angle[Chest] = {0, kicking ? -8 * e : 6 * e, 0};
  return p;
}

KeyPose sway(int i, double e) {  // the calm one: big, slow, one stop every beat
  KeyPose p = neutral();
  const double s = (i % 2) ? 1.0 : -1.0;
  p.root = {5.0 * e * s, -2.0 * e, 0};
  p.angle[Hips] = {6 * e * s, 0, 0};
  p.angle[Spine] = {-4 * e * s, 0, 0};
  p.angle[Chest] = {-6 * e * s, 0, 0};
  p.angle[Head] = {8 * e * s, 0, 0};
  p.angle[LUpArm] = {-70 + 15 * e * s, 10 * e, 0};
  p.angle[RUpArm] = {70 + 15 * e * s, 10 * e, 0};
  p.angle[LUpLeg] = {-5 * e * s, 0, 0};
  p.angle[RUpLeg] = {-5 * e * s, 0, 0};
  return p;
}

constexpr Move kMoves[] = {step_touch, arm_pump, twist, clap, kick, sway};
constexpr int kMoveCount = static_cast<int>(sizeof kMoves / sizeof kMoves[0]);

double min_jerk(double t) { return t * t * t * (10.0 + t * (-15.0 + 6.0 * t)); }

Eigen::Quaterniond key_rotation(const Eigen::Vector3d& zxy) {
  const int axes[3] = {2, 0, 1};
  const double deg[3] = {zxy[0], zxy[1], zxy[2]};
  return euler_to_quat(axes, deg);
}

}  // namespace

Skeleton standard_skeleton() {
  struct Def {
    const char* name;
    int parent;
    Eigen::Vector3d offset;
    bool end;
    Eigen::Vector3d end_site;
  };
  const Def defs[kJoints] = {
      {"Hips", -1, {0, 0, 0}, false, {}},
      {"Spine", Hips, {0, 10, 0}, false, {}},
      {"Chest", Spine, {0, 15, 0}, false, {}},
      {"Neck", Chest, {0, 20, 0}, false, {}},
      {"Head", Neck, {0, 8, 2}, true, {0, 18, 0}},
      {"LeftCollar", Chest, {3, 16, 0}, false, {}},
      {"LeftUpArm", LCollar, {14, 0, 0}, false, {}},
      {"LeftLowArm", LUpArm, {27, 0, 0}, false, {}},
      {"LeftHand", LLowArm, {24, 0, 0}, true, {16, 0, 0}},
      {"RightCollar", Chest, {-3, 16, 0}, false, {}},
      {"RightUpArm", RCollar, {-14, 0, 0}, false, {}},
      {"RightLowArm", RUpArm, {-27, 0, 0}, false, {}},
      {"RightHand", RLowArm, {-24, 0, 0}, true, {-16, 0, 0}},
      {"LeftUpLeg", Hips, {9, -6, 0}, false, {}},
      {"LeftLeg", LUpLeg, {0, -42, 0}, false, {}},
      {"LeftFoot", LLeg, {0, -41, 0}, false, {}},
      {"LeftToe", LFoot, {0, -6, 13}, true, {0, 0, 6}},
      {"RightUpLeg", Hips, {-9, -6, 0}, false, {}},
      {"RightLeg", RUpLeg, {0, -42, 0}, false, {}},
      {"RightFoot", RLeg, {0, -41, 0}, false, {}},
      {"RightToe", RFoot, {0, -6, 13}, true, {0, 0, 6}},
  };
  Skeleton s;
  for (const auto& d : defs) {
    Joint j;
    j.name = d.name;
    j.parent = d.parent;
    j.offset = d.offset;
    j.channels = kRot;
    j.has_end_site = d.end;
    j.end_site = d.end_site;
    s.joints.push_back(j);
  }
  s.joints[Hips].channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation,
                             Channel::Xrotation, Channel::Yrotation};
  s.index_channels();
  return s;
}

GeneratedClip generate_dance_clip(const DancerClipSpec& spec) {
  GeneratedClip g;
  MotionClip& clip = g.clip;
  clip.skeleton = standard_skeleton();
  clip.frame_time = 1.0 / spec.fps;
  clip.frames = static_cast<int>(std::lround(spec.seconds * spec.fps));
  clip.values.assign(static_cast<size_t>(clip.frames) * static_cast<size_t>(clip.skeleton.channel_count), 0.0);
  clip.name = "builtin_" + std::to_string(static_cast<int>(std::lround(spec.bpm))) + "bpm_s" + std::to_string(spec.seed);

  std::mt19937 rng(spec.seed);
  const double beat_s = 60.0 / spec.bpm;
  const Eigen::Vector3d hip_rest(0, 93, 0);

  // A phrase is 8 beats of one move at one energy; half-time phrases stop every other beat.
  std::vector<KeyPose> keys;
  std::vector<double> key_t;
  double t = 0.0;
  int move = static_cast<int>(rng() % kMoveCount);
  keys.push_back(neutral());
  key_t.push_back(0.0);
  while (t < spec.seconds + 2 * beat_s) {
    const double energy = std::uniform_real_distribution<double>(0.35, 1.0)(rng);
    const int step = (rng() % 4 == 0) ? 2 : 1;  // half-time phrase: calmer, fewer stops
    for (int b = 0; b < 8; b += step) {
      t += step * beat_s;
      keys.push_back(kMoves[move](b / step, energy));
      key_t.push_back(t);
    }
    move = (move + 1 + static_cast<int>(rng() % (kMoveCount - 1))) % kMoveCount;
  }

  std::normal_distribution<double> noise(0.0, spec.jitter_deg);
  std::vector<double> prev(static_cast<size_t>(clip.skeleton.channel_count), 0.0);
  Pose pose;
  pose.resize(kJoints);
  size_t k = 0;
  for (int f = 0; f < clip.frames; ++f) {
    const double tf = f / spec.fps;
    while (k + 2 < key_t.size() && key_t[k + 1] <= tf) ++k;
    const double u = std::clamp((tf - key_t[k]) / (key_t[k + 1] - key_t[k]), 0.0, 1.0);
    const double s = min_jerk(u);
    const KeyPose& a = keys[k];
    const KeyPose& b = keys[k + 1];
    for (int j = 0; j < kJoints; ++j) {
      const auto ju = static_cast<size_t>(j);
      const Eigen::Quaterniond qa = key_rotation(a.angle[j]);
      const Eigen::Quaterniond qb = align_hemisphere(key_rotation(b.angle[j]), qa);
      pose.rotation[ju] = qa.slerp(s, qb);
      if (spec.jitter_deg > 0.0)
        pose.rotation[ju] = pose.rotation[ju] * key_rotation(Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
      pose.translation[ju] = clip.skeleton.joints[ju].offset;
    }
    pose.translation[Hips] = hip_rest + a.root + s * (b.root - a.root);
    pose_to_channels(clip.skeleton, pose, f ? prev.data() : nullptr, clip.frame(f));
    std::copy(clip.frame(f), clip.frame(f) + clip.skeleton.channel_count, prev.begin());
  }
  for (size_t i = 1; i < key_t.size(); ++i) {
    const int f = static_cast<int>(std::lround(key_t[i] * spec.fps));
    if (f > 0 && f < clip.frames - 1) g.stop_frames.push_back(f);
  }
  return g;
}

std::vector<GeneratedClip> builtin_dance_clips() {
  std::vector<GeneratedClip> out;
  // A stop on every beat within the preferred warp (0.9-1.1) from 82 to 203 bpm: the fast songs (170-200
  // bpm metal and ragtime) need clips of their own, or the dancer can stop only on every other beat.
  const double tempi[] = {90, 100, 110, 120, 128, 140, 160, 185};
  std::uint32_t seed = 11;
  for (double bpm : tempi) {
    DancerClipSpec spec;
    spec.bpm = bpm;
    spec.seconds = 32.0;
    spec.seed = seed++;
    spec.jitter_deg = 0.05;
    out.push_back(generate_dance_clip(spec));
  }
  return out;
}

}  // namespace d2m
