#pragma once
// One captured (or generated) motion: a skeleton and its channel values, frame by frame, exactly as a
// BVH file holds them, plus the frame rate the clip really has (which may differ from the header).
#include <string>
#include <vector>

#include "pose.hpp"
#include "skeleton.hpp"

namespace d2m {

struct MotionClip {
  std::string name;
  Skeleton skeleton;
  double frame_time = 1.0 / 60.0;  // seconds per frame as written in the file
  int frames = 0;
  std::vector<double> values;  // frames * skeleton.channel_count

  double fps() const { return 1.0 / frame_time; }
  double duration_s() const { return frames * frame_time; }
  const double* frame(int f) const { return values.data() + static_cast<size_t>(f) * skeleton.channel_count; }
  double* frame(int f) { return values.data() + static_cast<size_t>(f) * skeleton.channel_count; }
  Pose pose(int f) const {
    Pose p;
    channels_to_pose(skeleton, frame(f), p);
    return p;
  }
};

}  // namespace d2m
