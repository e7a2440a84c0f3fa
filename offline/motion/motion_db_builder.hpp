#pragma once
// Builds a motion database from clips: one skeleton, shared joint weights, keyframes and intensity
// per clip, heading-aligned connectability features per frame, and the table of connectable
// keyframe-to-keyframe transitions.
#include <string>
#include <vector>

#include "motion_analysis.hpp"
#include "rt/motion/motion_clip.hpp"
#include "rt/motion/motion_db.hpp"

namespace d2m {

struct ClipInput {
  MotionClip clip;  // frame_time already set to the true rate
  std::string style;
};

struct BuildOptions {
  MotionAnalysisParams analysis;
  ConnectabilityThresholds thresholds;
};

// Clips on different skeletons are retargeted onto one canonical humanoid (rt/motion/humanoid_clip) at
// the first clip's size. Throws InputError if there are none, or if they differ and one has no
// humanoid's required bones (naming it and them).
MotionDatabase build_motion_db(const std::vector<ClipInput>& clips, const BuildOptions& options = {});

// Pose and velocity distance between two frames' features (see DbClip::features).
struct SeamCost {
  float pose, velocity;
};
SeamCost seam_cost(const float* a, const float* b, size_t feature_joints);


}  // namespace d2m
