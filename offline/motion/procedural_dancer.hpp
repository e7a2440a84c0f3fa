#pragma once
// The built-in dancer: rhythmic move primitives on a standard 23-joint skeleton (centimetres, Y up,
// facing +Z) that hit a distinct stop pose on every beat. Between stops every joint follows a
// minimum-jerk curve, so angular speed is exactly zero at each stop: the keyframes are known.
#include <cstdint>
#include <vector>

#include "rt/motion/motion_clip.hpp"

namespace d2m {

Skeleton standard_skeleton();

struct DancerClipSpec {
  double bpm = 120.0;
  double seconds = 30.0;
  double fps = 60.0;
  std::uint32_t seed = 1;
  double jitter_deg = 0.0;  // optional per-frame noise, as in captured data
};

struct GeneratedClip {
  MotionClip clip;
  std::vector<int> stop_frames;  // frames at which a stop pose is hit (the ground truth keyframes)
};

GeneratedClip generate_dance_clip(const DancerClipSpec& spec);

// The default library: several tempi and moves, a few minutes in all, deterministic.
std::vector<GeneratedClip> builtin_dance_clips();

}  // namespace d2m
