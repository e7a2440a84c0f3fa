#include "motion_sequencer.hpp"

#include <algorithm>
#include <cmath>

#include "rt/motion/rotation.hpp"

namespace d2m {
namespace {

double smootherstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (x * (6 * x - 15) + 10);  // zero first and second derivatives at both ends
}

}  // namespace

MotionSequencer::MotionSequencer(const MotionDatabase& db, double blend_s) : db_(db), fade_s_(2 * blend_s) {
  const size_t nj = db.skeleton.joints.size();
  tmp_.resize(nj);
  a_.resize(nj);
  b_.resize(nj);
  off_rot_.assign(nj, Eigen::Quaterniond::Identity());
  off_pos_.assign(nj, Eigen::Vector3d::Zero());
}

void MotionSequencer::append(MotionPiece p) {
  if (!pieces_.empty()) {
    const double d = p.t1 - p.t0;
    p.t0 = pieces_.back().t1;
    p.t1 = p.t0 + d;
  } else if (started_) {
    const double d = p.t1 - p.t0;
    p.t0 = std::max(p.t0, now_);
    p.t1 = p.t0 + d;
  }
  pieces_.push_back(p);
}

double MotionSequencer::src_at(const MotionPiece& p, double t) const {
  return p.src0 + (t - p.t0) * p.scale();
}

void MotionSequencer::retime_end(size_t i, double t1) {
  if (i >= pieces_.size()) return;
  MotionPiece& p = pieces_[i];
  if (i == 0 && started_ && now_ > p.t0) {
    // Remap the rest of the current piece from where it is now: no jump in the pose.
    const double s = src_at(p, now_);
    p.src0 = s;
    p.t0 = now_;
    t1 = std::max(t1, now_ + 1e-3);
  }
  const double shift = t1 - p.t1;
  p.t1 = t1;
  for (size_t k = i + 1; k < pieces_.size(); ++k) pieces_[k].t0 += shift, pieces_[k].t1 += shift;
}

void MotionSequencer::truncate_after(size_t i) {
  if (i + 1 < pieces_.size()) pieces_.erase(pieces_.begin() + static_cast<long>(i + 1), pieces_.end());
}

void MotionSequencer::raw_pose(int c, double src, Pose& out) { db_.pose_at(c, src, out, tmp_); }

void MotionSequencer::world_pose(const MotionPiece& p, const RootMap& m, double src, Pose& out) {
  raw_pose(p.clip, src, out);
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(m.yaw, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d r = out.translation[static_cast<size_t>(root_)];
  const Eigen::Vector3d d = yaw * (r - m.src_anchor);
  out.translation[static_cast<size_t>(root_)] = {m.world_anchor.x() + d.x(), r.y(), m.world_anchor.z() + d.z()};
  out.rotation[static_cast<size_t>(root_)] = yaw * out.rotation[static_cast<size_t>(root_)];
}

void MotionSequencer::enter(const MotionPiece& next) {
  const auto root = static_cast<size_t>(root_);
  raw_pose(next.clip, next.src0, a_);
  RootMap m;
  m.src_anchor = a_.translation[root];
  const double h_in = heading_of(a_.rotation[root]);
  if (!started_) {
    m.yaw = -h_in;  // the dancer starts at the origin, facing +Z
    map_ = m;
    started_ = true;
    return;
  }
  // The outgoing pose at its end, in the world, with whatever offset it still carries.
  world_pose(last_, last_map_, last_.src1, b_);
  const double w_out = 1.0 - smootherstep((next.t0 - off_start_) / fade_s_);
  if (w_out > 0)
    for (size_t k = 0; k < b_.rotation.size(); ++k) {
      b_.rotation[k] = Eigen::Quaterniond::Identity().slerp(w_out, off_rot_[k]) * b_.rotation[k];
      b_.translation[k] += w_out * off_pos_[k];
    }
  raw_pose(last_.clip, last_.src1, tmp_);
  m.world_anchor = b_.translation[root];
  m.yaw = last_map_.yaw + heading_of(tmp_.rotation[root]) - h_in;
  if (last_.clip == next.clip && std::abs(last_.src1 - next.src0) < 1e-6) {
    map_ = last_map_;  // continuing the same clip: the root follows its own captured path
    return;
  }
  map_ = m;
  world_pose(next, map_, next.src0, a_);
  for (size_t k = 0; k < a_.rotation.size(); ++k) {
    off_rot_[k] = align_hemisphere(b_.rotation[k] * a_.rotation[k].conjugate(), Eigen::Quaterniond::Identity());
    off_pos_[k] = b_.translation[k] - a_.translation[k];
  }
  off_start_ = next.t0;
}

void MotionSequencer::sample(double t, Pose& out, std::vector<ShownKeyframe>* shown) {
  if (pieces_.empty()) return;  // keeps `out` as it was: the caller holds the last pose
  if (!started_) enter(pieces_.front());
  while (pieces_.size() > 1 && t >= pieces_.front().t1) {
    const MotionPiece& done = pieces_.front();
    if (shown) {
      const DbClip& c = db_.clips[static_cast<size_t>(done.clip)];
      shown->push_back({done.t1, done.clip, c.keyframes[static_cast<size_t>(done.to_key)], done.beat_locked,
                        done.warp_fallback, done.scale()});
    }
    last_ = done;
    last_map_ = map_;
    pieces_.pop_front();
    enter(pieces_.front());
  }
  now_ = t;
  const MotionPiece& p = pieces_.front();
  const double src = std::clamp(src_at(p, t), std::min(p.src0, p.src1), std::max(p.src0, p.src1));
  world_pose(p, map_, src, out);
  cur_clip_ = p.clip, cur_src_ = src;
  const double w = 1.0 - smootherstep((t - off_start_) / fade_s_);
  if (w > 0)
    for (size_t k = 0; k < out.rotation.size(); ++k) {
      out.rotation[k] = Eigen::Quaterniond::Identity().slerp(w, off_rot_[k]) * out.rotation[k];
      out.translation[k] += w * off_pos_[k];
    }
}

}  // namespace d2m
