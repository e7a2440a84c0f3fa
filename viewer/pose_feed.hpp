#pragma once
// The live engine's 100 Hz pose stream, resampled to the display's rate: the viewer reads the pose bus
// (never blocking its writer) and interpolates between the two poses around the display time.
#include "rt/motion/pose.hpp"
#include "rt/live/pose_bus.hpp"

namespace d2m::viewer {

class PoseFeed {
 public:
  explicit PoseFeed(const PoseBus& bus) : bus_(bus) {}
  // The pose at `t` (audio seconds), from the newest poses on the bus; false until two poses exist.
  bool pose_at(double t, Pose& out);
  // Display time: one pose period behind the newest pose, so there is always a pose on each side.
  double display_time() const;
  const PoseFrame& newest() const { return b_; }

 private:
  const PoseBus& bus_;
  PoseFrame a_, b_;
};

}  // namespace d2m::viewer
