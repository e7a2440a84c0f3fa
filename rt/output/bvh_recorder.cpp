#include "bvh_recorder.hpp"

#include <charconv>
#include <cstdio>
#include <ostream>
#include <unistd.h>

#include "rt/core/atomic_file.hpp"
#include "rt/motion/bvh_export.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/core/error.hpp"
#include "rt/motion/motion_clip.hpp"

namespace d2m {

namespace {
// The recording is written the way every importer reads alike (rt/motion/bvh_export): joints with
// position channels keep them, with OFFSET zero and their whole local position in the channels.
Skeleton recording_skeleton(const Skeleton& s) {
  std::vector<bool> keep(s.joints.size(), false);
  for (size_t j = 0; j < s.joints.size(); ++j)
    for (Channel c : s.joints[j].channels) keep[j] = keep[j] || !is_rotation(c);
  return export_skeleton(s, keep);
}
}  // namespace

BvhRecorder::BvhRecorder(const std::string& path, const Skeleton& s, double frame_time)
    : path_(path), tmp_(path + ".frames." + std::to_string(::getpid()) + ".tmp"), skeleton_(recording_skeleton(s)), frame_time_(frame_time) {
  motion_ = std::fopen(tmp_.c_str(), "w+b");
  if (!motion_) throw InputError("cannot write " + path + ": its directory is not writable");
  writer_ = std::make_unique<DiskWriter>(motion_);
  prev_.assign(static_cast<size_t>(skeleton_.channel_count), 0.0);
  cur_.assign(static_cast<size_t>(skeleton_.channel_count), 0.0);
}

BvhRecorder::~BvhRecorder() {
  if (writer_) writer_->drain();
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
  writer_->write(line_);
  prev_.swap(cur_);
  ++frames_;
}

void BvhRecorder::finish() {
  if (!motion_) return;
  writer_->drain();
  if (writer_->failed()) throw InputError("cannot write " + path_ + ": writing its frames failed (disk full?)");
  const auto written = static_cast<long>(writer_->written());
  if (written == 0) {  // a 0-frame BVH breaks importers (Blender's among them): none is written
    std::fprintf(stderr, "d2m: no pose was recorded; %s is not written\n", path_.c_str());
    std::fclose(motion_);
    motion_ = nullptr;
    std::remove(tmp_.c_str());
    return;
  }
  MotionClip header;
  header.name = "live";
  header.skeleton = skeleton_;
  header.frame_time = frame_time_;
  header.frames = 0;
  std::string h = bvh_string(header);
  const std::string zero = "Frames: 0\n";
  h.replace(h.rfind(zero), zero.size(), "Frames: " + std::to_string(written) + "\n");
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
