#pragma once
// Offline dance synthesis (paper section 4): on the music's beat grid, a chain of motion pieces
// (keyframe-to-keyframe spans of library clips) time-warped so that each piece's closing keyframe lands
// on a beat, joined only where the database says the seam is connectable, chosen by a beam search that
// rewards rhythm fit, seam quality, and intensity agreement (per step, and the Bhattacharyya coefficient
// of each music segment's intensity histograms), then rendered with blended seams.
#include <cstdint>
#include <string>
#include <vector>

#include "foot_lock.hpp"
#include "offline/music/music_analysis.hpp"
#include "rt/motion/motion_clip.hpp"
#include "rt/motion/motion_db.hpp"

namespace d2m {

struct DanceOptions {
  std::uint32_t seed = 1;
  bool random_selection = false;  // the paper's control: random pieces, natural speed, same blending
  double min_scale = 0.9, max_scale = 1.1;  // time-warp range of eq. 10
  int beam = 48;
  double seam_weight = 4.0;       // per unit of normalised seam cost
  double intensity_weight = 3.0;  // per unit of rank difference between music and motion intensity
  double bhattacharyya_weight = 4.0;  // per segment
  double two_beat_penalty = 8.0;  // for a piece that spans two beats (one beat without a stop)
  // A join of two pieces whose stop is shallow (W rises less than stop_depth median Ws into the keyframe,
  // or out of it, at a seam or within a clip) costs up to stop_weight: the dance would not visibly stop
  // on the beat (measured: bench/parameters.md).
  double stop_weight = 3.0;
  double stop_depth = 0.3;
  double repeat_penalty = 3.0;    // for a piece used among the last 16: no looping between two poses
  double jitter = 0.05;           // seeded noise on scores: near-equal choices differ between seeds
  double blend_s = 0.15;          // half-width of a seam's cross-fade
  bool contrast = true;           // hold before a sharp rise of intensity, burst after it
  bool foot_lock = true;          // pin planted feet (offline/dance/foot_lock)
  double contrast_rise = 0.35;    // rise of the music's intensity rank (2 beats after vs 2 before) that counts
};

struct DanceStep {
  int clip = 0;
  int from_key = 0, to_key = 0;   // keyframe indices in the clip
  double t0 = 0, t1 = 0;          // music time the piece spans
  double scale = 1.0;             // source seconds per music second
  bool seam = false;              // entered by a transition (not continuing the same clip)
  float seam_pose = 0, seam_velocity = 0;
  bool beat_locked = false;       // the closing keyframe falls on a beat and the scale is in range
  int segment = 0;                // music segment index
};

struct Dance {
  std::vector<DanceStep> steps;
  MotionClip motion;              // frame 0 at music time 0, at the library's frame rate
  std::vector<double> segment_bhattacharyya;
  std::vector<double> contrast_rises;  // music times of the rises that got a hold and a burst
  FootLockReport foot_lock;
};

Dance synthesize_dance(const MotionDatabase& db, const MusicAnalysis& music, const DanceOptions& options);

// JSON report: per music segment the pieces with clip, source frames, scale and seam costs, and the
// keyframe times beside the beat times.
std::string dance_report_json(const MotionDatabase& db, const MusicAnalysis& music, const Dance& dance);

}  // namespace d2m
