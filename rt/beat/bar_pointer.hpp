#pragma once
// The bar-pointer state space of Krebs, Böck & Widmer, "An efficient state-space model for joint tempo
// and meter tracking" (ISMIR 2015): a state is (meter, beat period in frames, position in the bar in
// frames), for each meter the rhythm model knows. Within a beat the position advances one state per
// frame, so positions need no discretisation; only where a beat ends may the period change (probability
// ∝ exp(-λ |q/p - 1|), times the listeners' tempo preference), and only where a bar ends, rarely, the
// meter. Tempo changes at every beat, not only at bar ends as in the paper's downbeat model: otherwise
// shorter bars could follow the timing more often than longer ones, and the meter would be biased
// toward them. Competing meters, tempo octaves and phases all stay alive in
// the one space and the evidence over time decides between them: offline by Viterbi (bar_pointer_decode),
// live by forward filtering (rt/beat/bar_pointer_filter.hpp).
#include <cstdint>
#include <vector>

#include "beat_change.hpp"
#include "rt/core/prefaulted_allocator.hpp"
#include "rhythm_model.hpp"

namespace d2m {

struct BarPointerConfig {
  double frame_rate = 44100.0 / 512;
  double min_bpm = 55, max_bpm = 215;  // madmom's defaults
  double transition_lambda = 100;      // madmom's default; the values tried: bench/parameters.md
  double meter_change = 1e-6;          // probability per bar of changing the meter
  // Preferred tempo (van Noorden & Moelants 1999, Moelants 2002: near 120 bpm), a log-normal over
  // tempo `prior_octaves` wide, applied to the start and, raised to prior_weight, to every beat.
  // Weighed at every beat it fixed no tempo octave without breaking fast songs, so by default it
  // weighs the start only (bench/parameters.md).
  double prior_bpm = 120, prior_octaves = 1.0, prior_weight = 0.0;
  // The observations' log-likelihoods are scaled by this: neighbouring frames are far from independent
  // (an onset spans several), so unscaled they outweigh the transitions and the tempo preference.
  // Chosen by cross-validation (bench/parameters.md).
  double observation_weight = 0.3;
};

class BarPointerSpace {
 public:
  struct Block {
    int meter, period, offset, length;  // states offset..offset+length-1: positions 0..meter*period-1
  };
  // A state where a beat begins, and the arcs into it from states where a beat ends.
  struct Entry {
    int state, block, beat, arc_begin, arc_end;
  };
  struct Arc {
    int from;      // the state a beat ends in
    float log_p;   // its probability, and the same in the linear domain
    float p;
  };

  // The meters, and the observation class of each beat position, come from the model.
  BarPointerSpace(const BarPointerConfig& config, const RhythmModel& model);

  const BarPointerConfig& config() const { return cfg_; }
  int states() const { return states_; }
  int cells() const { return cells_; }
  int min_period() const { return pmin_; }
  int max_period() const { return pmax_; }
  const std::vector<Block>& blocks() const { return blocks_; }
  const std::vector<Entry>& entries() const { return entries_; }
  const std::vector<Arc>& arcs() const { return arcs_; }
  // The observation class of each state (RhythmModel: kind * cells + cell).
  const std::vector<std::uint8_t>& classes() const { return class_; }
  // The same as runs of consecutive states of one class (a cell of a beat): the inner loops multiply or
  // add one number over a run, which vectorises, instead of looking each state's class up.
  struct Run {
    int begin, end, cls;
  };
  const std::vector<Run>& runs() const { return runs_; }
  // Log probability of each state at the start: the tempo prior over blocks, uniform within a block.
  const std::vector<float>& initial_log() const { return init_log_; }
  double bpm_of_period(int period) const { return 60.0 * cfg_.frame_rate / period; }
  // The block a state belongs to.
  int block_of(int state) const;

 private:
  BarPointerConfig cfg_;
  int cells_, states_ = 0, pmin_ = 0, pmax_ = 0;
  std::vector<Block> blocks_;
  std::vector<Entry> entries_;
  std::vector<Arc> arcs_;
  std::vector<std::uint8_t> class_;
  std::vector<Run> runs_;
  std::vector<float> init_log_;
};

struct DecodedBeat {
  int frame;        // feature frame of the beat
  int beat_in_bar;  // 1 = downbeat
  int meter;
  double bpm;
};

// The most likely path through the space for a whole song of feature frames (Viterbi), fed a frame at a
// time: the forward pass runs as the frames come (beside whatever makes them), the path is traced back
// at the end. Memory: a byte per beat-start state per frame.
// Within a beat the path is fixed, so a beat's score where it ends is its score where it began plus the
// observations along it: per observation class, a running sum over time, differenced at the class's
// cells of the beat. Each frame then costs a few numbers per beat (the space's beat ends and arcs), not
// one per state: a state's score is only formed for the last frame, to find where the path ends.
class BarPointerViterbi {
 public:
  // Both must outlive the decoder.
  BarPointerViterbi(const BarPointerSpace& space, const RhythmModel& model);
  // Room for this many frames at once, where the caller knows about how many will come.
  void reserve(size_t frames) { back_.reserve(frames * entries_); }
  // `chroma` (BandFlux::chroma() of the same frame) feeds the model's beat-level part, when it has one;
  // without it, or with a null one, that part is left out.
  void push(const FluxFrame& frame, const Chroma* chroma = nullptr);
  // The same with the frame's log-likelihoods under each of the model's classes already computed
  // (RhythmModel::log_likelihoods; they may come from another thread).
  void push_scored(const float* log_likelihoods, const Chroma* chroma = nullptr);
  // The beats of the best path through every frame pushed; the decoder is spent.
  std::vector<DecodedBeat> finish();

 private:
  // Beat e's score at time t when it began at t0 and has reached position `upto` (inclusive).
  double along(size_t e, long t0, int upto) const;
  size_t slot(long t) const { return static_cast<size_t>(t) & mask_; }  // negative times too: the ring is prefilled

  const BarPointerSpace& sp_;
  const RhythmModel& model_;
  size_t entries_, classes_, pairs_;
  size_t mask_;  // the rings hold a power of two of frames, more than the longest beat and one
  std::vector<float> ll_;
  // Rings over time: per class the running sum of its observations (0 before the first frame); per
  // pair of classes that meet inside a beat, the first's sum less the second's; per beat start, the
  // score it began with (the start distribution before the first frame). The differences' ring is held
  // twice, one copy after the other, so that a beat's rows are one run from where it began.
  std::vector<double> sums_, pair_diff_;
  std::vector<double, PrefaultedAllocator<double>> began_;
  std::vector<double> initial_, ended_;
  std::vector<std::pair<int, int>> pair_classes_;
  // Per beat: its length, the classes of its first and last cells, and where each later cell begins
  // with the pair of classes that meet there: beat e's are meets_[meet_begin_[e] .. meet_begin_[e + 1]).
  struct Meet {
    int pos, pair;
  };
  std::vector<int> period_, first_class_, last_class_, meet_begin_;
  std::vector<Meet> meets_;
  std::vector<int> meet_offset_;  // per meet, where its difference is from the beat's first row
  std::vector<int> arc_beat_;       // per arc, the beat whose end it leaves from
  std::vector<double> arc_log_p_, arc_score_;
  std::vector<std::uint8_t, PrefaultedAllocator<std::uint8_t>> back_;  // per frame, per beat start: which arc won
  BeatChange change_;         // the model's beat-level part, when it has one
  std::vector<int> kind_;      // per beat start, its kind
  long frames_ = 0;
};

std::vector<DecodedBeat> bar_pointer_decode(const BarPointerSpace& space, const RhythmModel& model,
                                            const std::vector<FluxFrame>& frames, const std::vector<Chroma>* chroma = nullptr);

}  // namespace d2m
