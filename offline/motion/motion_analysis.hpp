#pragma once
// Motion analysis of paper section 2: joint angular speeds, the Weight Effort W(f) (eq. 1), keyframes
// at its local minima (eq. 2, "stop poses") and motion intensity, the mean W between keyframes.
#include <vector>

#include "rt/motion/motion_clip.hpp"

namespace d2m {

struct MotionAnalysisParams {
  double vector_smoothing_frames = 1.0;  // Gaussian sigma on angular velocity vectors: averages per-frame jitter out
  double smoothing_s = 0.03;       // Gaussian sigma applied to W to find stops; mocap jitter makes raw minima meaningless
  double min_separation_s = 0.18;  // two stops closer than this are one stop (no dancer stops 6 times a second)
  double min_prominence = 0.12;    // depth of a minimum below its lower neighbouring peak, as a fraction of median W
  double dead_joint_rad_s = 0.05;  // joints moving less than this (RMS) carry no motion
  double max_joint_rad_s = 25.0;   // faster is a capture glitch (a T-pose first frame, a flipped joint), not dance
};

struct MotionAnalysis {
  std::vector<double> weights;     // alpha_i per joint
  std::vector<float> speeds;       // frames x joints, rad/s, from quaternion differences
  std::vector<double> effort;      // W(f), smoothed
  std::vector<int> keyframes;      // stop-pose frames, increasing
  std::vector<double> intensity;   // mean W over [keyframes[i], keyframes[i+1])
};

// Per-frame, per-joint angular speed |theta_dot| in rad/s at `fps`: the angle of the relative rotation
// between neighbouring frames (central difference), never Euler-angle deltas. With sigma_frames > 0
// the angular velocity vectors are smoothed before their length is taken.
std::vector<float> joint_angular_speeds(const MotionClip& clip, double fps, double max_rad_s = 25.0,
                                       double sigma_frames = 0.0);

// Local minima of `w` with the given separation (samples) and prominence (absolute units).
std::vector<int> find_minima(const std::vector<double>& w, int min_separation, double min_prominence);

MotionAnalysis analyze_motion(const MotionClip& clip, double fps, const MotionAnalysisParams& params = {});

// The same with given weights (a library shares one set of weights so intensities compare across clips)
// and precomputed speeds.
MotionAnalysis analyze_motion(std::vector<float> speeds, std::vector<double> weights, int frames, size_t joints,
                              double fps, const MotionAnalysisParams& params);

}  // namespace d2m
