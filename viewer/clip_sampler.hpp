#pragma once
// A BVH clip as a function of time: the pose at any second, slerped between the two nearest frames.
#include "rt/motion/motion_clip.hpp"
#include "rt/motion/pose.hpp"

namespace d2m::viewer {

class ClipSampler {
 public:
  explicit ClipSampler(const MotionClip& clip) : clip_(clip) {}
  void pose_at(double t, Pose& out);
  double duration_s() const { return clip_.duration_s(); }
  // The lowest point (joint or end site) the clip reaches: where its floor is.
  double floor_y() const;

 private:
  const MotionClip& clip_;
  Pose b_;
};

}  // namespace d2m::viewer
