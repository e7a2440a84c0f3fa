#pragma once
// Poses for a troupe (--dancers N) from finished dances: dancer i dances clip i % clips (the variations
// of `d2m dance --variations`). Unless in unison, dancers sharing a clip dance it as a canon, each
// `step_s` (a whole number of bars) further on, wrapping round, and every other one mirrored.
#include <vector>

#include "clip_sampler.hpp"
#include "rt/motion/motion_clip.hpp"

namespace d2m::viewer {

class TroupeSampler {
 public:
  TroupeSampler(const std::vector<const MotionClip*>& clips, int dancers, bool unison, double step_s);
  void poses_at(double t, std::vector<Pose>& poses, std::vector<bool>& mirror);
  int dancers() const { return dancers_; }

 private:
  std::vector<ClipSampler> samplers_;
  int dancers_;
  bool unison_;
  double step_s_;
};

}  // namespace d2m::viewer
