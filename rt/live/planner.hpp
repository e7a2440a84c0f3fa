#pragma once
// The look-ahead planner of the live engine. It keeps a beat grid (the last predicted beat and the
// period, from the tracker's events) and always holds at least `lookahead_s` of motion planned ahead in
// a MotionSequencer: keyframe-to-keyframe pieces of database clips, continued within a clip or joined
// only through the database's connectable transitions, each time-warped so that its closing keyframe
// lands on a predicted beat.
//
// Choice: every way on (the clip continuing, or a transition) is placed on the grid and scored, together
// with the best piece that could follow it (a two-step look-ahead), and the cheapest is appended.
//
// Time warp: a piece spanning m beats (m = 1..4) plays at scale s = source duration / (m * period). The
// planner prefers s in [min_scale, max_scale] (paper eq. 10). When no continuation fits, the documented
// fallback is the closest fit within [fallback_min, fallback_max], still landing on the beat and flagged
// `warp_fallback`; beyond that, the piece plays at natural speed, not beat-locked.
//
// Replanning: each new beat event moves the grid; the ends of planned pieces snap to the new grid (the
// current piece is remapped from its present source position, so nothing jumps). When the tempo moves by
// more than `replan_tempo_change`, or lock is gained or lost, everything after the current piece is
// dropped and planned again.
//
// Idle: when no beat event has arrived for `lost_after_s` (silence, speech, a dead input) the planner
// picks its calmest pieces and plays them slowed by `idle_scale`: the dancer sways, and locks in again
// on the first beats that return.
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "rt/motion/motion_db.hpp"
#include "motion_sequencer.hpp"
#include "rt/motion/stop_depth.hpp"

namespace d2m {

struct PlannerConfig {
  double lookahead_s = 1.5;
  double min_scale = 0.9, max_scale = 1.1;
  double fallback_min = 0.75, fallback_max = 1.35;
  double lost_after_s = 4.0;
  double idle_scale = 0.8;
  double replan_tempo_change = 0.04;  // relative
  double seam_weight = 1.0;
  double intensity_weight = 2.0;
  // Per beat beyond the first that a piece spans, and for a warp outside [min_scale, max_scale]: a stop on
  // every beat is worth a faster piece: the fast songs' beats get more beat-locked keyframes
  // (bench/parameters.md).
  double extra_beat_penalty = 2.0;
  double fallback_penalty = 2.0;
  double repeat_penalty = 1.5;
  // As offline (offline/dance/dance_synthesis.hpp): a beat-locked join whose stop is shallow (W rises less than
  // stop_depth median Ws out of the keyframe the next piece leaves, or into the keyframe it ends on)
  // costs up to stop_weight per side: the dancer would glide through the beat (bench/parameters.md;
  // the built-in library's stops are all deep, so it matters for captured libraries).
  double stop_weight = 3.0;
  double stop_depth = 0.3;
  double jitter = 0.05;
  // Weight of the best next piece's cost in judging a piece (0: greedy, one piece at a time): a piece
  // that fits this beat but leaves no good way on costs the beats after it (bench/parameters.md).
  double lookahead_weight = 0.5;
  std::uint32_t seed = 1;
};

class Planner {
 public:
  Planner(const MotionDatabase& db, const PlannerConfig& config = {});

  // A beat the tracker committed: its predicted time (audio seconds), tempo and confidence.
  void on_beat(double t, double bpm, double confidence);
  // Live intensity in dB at audio time t.
  void on_intensity(double t, double db);
  // Retimes and extends the plan so that it covers at least now + lookahead_s.
  void update(double now);

  MotionSequencer& sequencer() { return seq_; }
  bool locked(double now) const { return have_grid_ && now - last_beat_seen_ < cfg_.lost_after_s; }
  double bpm() const { return period_ > 0 ? 60.0 / period_ : 0.0; }
  double planned_ahead(double now) const { return seq_.empty() ? 0.0 : seq_.planned_until() - now; }
  std::uint64_t replans() const { return replans_; }

 private:
  double nearest_grid(double t) const;
  struct Option {
    int clip, key;
    bool seam;
    float seam_cost;
  };
  static constexpr int kMaxOptions = 65;
  // The ways on from the end of `last`: its clip continuing, and the database's transitions.
  int options_from(const MotionPiece& last, Option* opts) const;
  // The best placement of `op` after `last` at time T (its closing keyframe on one of the next four
  // beats, or unlocked at natural speed), into `best`; returns its cost.
  double place(const Option& op, const MotionPiece& last, double T, bool lock, double noise, MotionPiece& best) const;
  void extend(double now);
  void snap_to_grid(double now);
  double keyframe_s(int clip, int key) const;

  const MotionDatabase& db_;
  PlannerConfig cfg_;
  MotionSequencer seq_;
  std::mt19937 rng_;
  std::vector<int> usable_;          // clips with at least one piece
  std::vector<size_t> trans_begin_;  // per (clip, key): first transition index; see planner.cpp
  std::vector<size_t> key_base_;     // per clip: index of its first keyframe in trans_begin_
  std::vector<std::vector<float>> piece_rank_;  // per clip and keyframe: intensity rank 0..1 of the piece
  StopDepths stops_;
  std::vector<float> music_db_;      // ring of recent intensity values
  size_t music_n_ = 0;
  double music_rank_ = 0.5;
  bool have_grid_ = false;
  double beat_t_ = 0, period_ = 0.5, last_beat_seen_ = -1e300;
  double planned_period_ = 0;  // the period the planned pieces were fitted to
  bool planned_locked_ = false;
  std::vector<std::int64_t> recent_;  // clip * 65536 + key of the last pieces
  std::array<Option, kMaxOptions> opts_{}, opts2_{};
  std::uint64_t replans_ = 0;
};

}  // namespace d2m
