#pragma once
// Plays a growing chain of motion pieces (keyframe-to-keyframe spans of database clips, each mapped onto
// an interval of audio time) as a stream of poses at increasing times. It is the live counterpart of the
// offline renderer: every piece starts where the previous one ended in heading and floor position, and a
// seam entered through a transition is hidden by an offset that fades out with a quintic (C2) ramp.
//
// The planner may move the end of any piece that has not finished (a beat arrived earlier or later than
// predicted). For the piece being played, the remaining source span is remapped from the current source
// position, so the pose never jumps; only the speed changes.
#include <deque>
#include <vector>

#include "rt/motion/motion_db.hpp"
#include "rt/motion/pose.hpp"

namespace d2m {

struct MotionPiece {
  int clip = 0;
  int from_key = 0, to_key = 0;  // keyframe indices in the clip; the piece ends on keyframe to_key
  double src0 = 0, src1 = 0;     // source seconds
  double t0 = 0, t1 = 0;         // audio seconds
  bool seam = false;             // entered through a transition, not continuing the same clip
  bool beat_locked = false;      // its closing keyframe was placed on a predicted beat
  bool warp_fallback = false;    // the time warp had to leave [min_scale, max_scale] to land on the beat
  float intensity = 0;           // the motion intensity of the span
  double scale() const { return (src1 - src0) / std::max(1e-9, t1 - t0); }
};

// A keyframe the sequencer has shown: the closing keyframe of a finished piece.
struct ShownKeyframe {
  double t = 0;
  int clip = 0, frame = 0;
  bool beat_locked = false;
  bool warp_fallback = false;
  double scale = 1.0;
};

class MotionSequencer {
 public:
  explicit MotionSequencer(const MotionDatabase& db, double blend_s = 0.15);

  // Appends a piece; its t0 is forced to the end of the chain (the first piece keeps its own).
  void append(MotionPiece piece);
  bool empty() const { return pieces_.empty(); }
  double planned_until() const { return pieces_.empty() ? -1e300 : pieces_.back().t1; }
  const MotionPiece& back() const { return pieces_.back(); }
  // Pieces not yet finished, the current one first.
  std::deque<MotionPiece>& pieces() { return pieces_; }
  // Moves the end of piece i (index into pieces()) to t1; later pieces shift to stay contiguous.
  // `now` is the time of the last sample: the current piece is remapped from there.
  void retime_end(size_t i, double t1);
  // Drops every piece after index i (to replan from its end).
  void truncate_after(size_t i);

  // The pose at time t (t must not decrease between calls). Finished pieces are retired, and their
  // closing keyframes appended to `shown`.
  void sample(double t, Pose& out, std::vector<ShownKeyframe>* shown);
  double last_sample_time() const { return now_; }
  // The clip and source time the last sample() played (-1 before the first).
  int current_clip() const { return cur_clip_; }
  double current_src() const { return cur_src_; }

 private:
  struct RootMap {
    double yaw = 0;
    Eigen::Vector3d src_anchor = Eigen::Vector3d::Zero(), world_anchor = Eigen::Vector3d::Zero();
  };
  void raw_pose(int clip, double src, Pose& out);
  void world_pose(const MotionPiece& p, const RootMap& m, double src, Pose& out);
  void enter(const MotionPiece& next);  // computes the root map and seam offset for `next`
  double src_at(const MotionPiece& p, double t) const;

  const MotionDatabase& db_;
  double fade_s_;
  int root_ = 0;
  std::deque<MotionPiece> pieces_;
  bool started_ = false;
  RootMap map_;
  MotionPiece last_;  // the piece retired most recently (for the seam of the next one)
  RootMap last_map_;
  double now_ = -1e300;
  Pose tmp_, a_, b_;
  std::vector<Eigen::Quaterniond> off_rot_;
  std::vector<Eigen::Vector3d> off_pos_;
  double off_start_ = -1e300;
  int cur_clip_ = -1;
  double cur_src_ = 0;
};

}  // namespace d2m
