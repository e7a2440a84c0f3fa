#include "bvh_recorder.hpp"

#include <charconv>
#include <ostream>
#include <unistd.h>

#include "rt/core/atomic_file.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/core/error.hpp"
#include "rt/motion/motion_clip.hpp"

namespace d2m {

BvhRecorder::BvhRecorder(const std::string& path, const Skeleton& s, double frame_time)
    : path_(path), tmp_(path + ".frames." + std::to_string(::getpid()) + ".tmp"), skeleton_(s), frame_time_(frame_time) {
  motion_ = std::fopen(tmp_.c_str(), "w+b");
  if (!motion_) throw InputError("cannot write " + path + ": its directory is not writable");
  prev_.assign(static_cast<size_t>(s.channel_count), 0.0);
  cur_.assign(static_cast<size_t>(s.channel_count), 0.0);
}

BvhRecorder::~BvhRecorder() {
  if (motion_) std::fclose(motion_), std::remove(tmp_.c_str());
}

void BvhRecorder::add(const Pose& pose) {
  pose_to_channels(skeleton_, pose, frames_ ? prev_.data() : nullptr, cur_.data());
  line_.clear();
  char buf[64];
  for (size_t c = 0; c < cur_.size(); ++c) {
    if (c) line_ += ' ';
    auto r = std::to_chars(buf, buf + sizeof buf, cur_[c], std::chars_format::fixed, 6);
    line_.append(buf, r.ptr);
  }
  line_ += '\n';
  std::fwrite(line_.data(), 1, line_.size(), motion_);
  prev_.swap(cur_);
  ++frames_;
}

void BvhRecorder::finish() {
  if (!motion_) return;
  std::fflush(motion_);
  MotionClip header;
  header.name = "live";
  header.skeleton = skeleton_;
  header.frame_time = frame_time_;
  header.frames = 0;
  std::string h = bvh_string(header);
  const std::string zero = "Frames: 0\n";
  h.replace(h.rfind(zero), zero.size(), "Frames: " + std::to_string(frames_) + "\n");
  write_file_atomically(path_, [&](std::ostream& o) {
    o << h;
    std::rewind(motion_);
    char buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, motion_)) > 0) o.write(buf, static_cast<std::streamsize>(n));
  });
  std::fclose(motion_);
  motion_ = nullptr;
  std::remove(tmp_.c_str());
}

}  // namespace d2m
