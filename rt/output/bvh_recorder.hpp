#pragma once
// Records a pose stream of any length as BVH in bounded memory: frames go to a temporary file as they
// come, and finish() writes the header (which must state the frame count) and the frames to the target
// atomically. Frames are written by a DiskWriter's thread, so a slow disk never holds up the pose clock;
// a frame the disk is too far behind for is dropped and counted. Destroyed without finish(), it leaves
// nothing behind.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "disk_writer.hpp"

#include "rt/motion/pose.hpp"
#include "rt/motion/skeleton.hpp"

namespace d2m {

class BvhRecorder {
 public:
  BvhRecorder(const std::string& path, const Skeleton& skeleton, double frame_time);
  ~BvhRecorder();
  BvhRecorder(const BvhRecorder&) = delete;
  BvhRecorder& operator=(const BvhRecorder&) = delete;

  void add(const Pose& pose);
  long frames() const { return frames_; }  // added (written, or dropped)
  std::uint64_t dropped() const { return writer_ ? writer_->dropped() : 0; }
  void finish();

 private:
  std::string path_, tmp_;
  Skeleton skeleton_;
  double frame_time_;
  std::FILE* motion_ = nullptr;
  std::unique_ptr<DiskWriter> writer_;
  long frames_ = 0;
  std::vector<double> prev_, cur_;
  std::string line_;
};

}  // namespace d2m
