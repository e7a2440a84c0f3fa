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

#include "rhythm_model.hpp"

namespace d2m {

struct BarPointerConfig {
  double frame_rate = 44100.0 / 512;
  double min_bpm = 55, max_bpm = 215;  // madmom's defaults
  double transition_lambda = 100;      // madmom's default (cross-validated F at 30 / 100 / 300: 0.749 / 0.796 / 0.769)
  double meter_change = 1e-6;          // probability per bar of changing the meter
  // Preferred tempo (van Noorden & Moelants 1999, Moelants 2002: near 120 bpm), a log-normal over
  // tempo `prior_octaves` wide, applied to the start and, raised to prior_weight, to every beat.
  // Weighed at every beat it fixed no tempo octave without breaking fast songs (cross-validated F at
  // weight 0, 1, 3, 10: 0.796, 0.796, 0.783, 0.774), so by default it weighs the start only.
  double prior_bpm = 120, prior_octaves = 1.0, prior_weight = 0.0;
  // The observations' log-likelihoods are scaled by this: neighbouring frames are far from independent
  // (an onset spans several), so unscaled they outweigh the transitions and the tempo preference.
  // Cross-validated on the reference clips (offline F): 0.1 0.781, 0.2 0.793, 0.3 0.796, 0.5 0.774, 1 0.750.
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
class BarPointerViterbi {
 public:
  // Both must outlive the decoder.
  BarPointerViterbi(const BarPointerSpace& space, const RhythmModel& model);
  // Room for this many frames at once, where the caller knows about how many will come.
  void reserve(size_t frames) { back_.reserve(frames * entry_best_.size()); }
  void push(const FluxFrame& frame);
  // The beats of the best path through every frame pushed; the decoder is spent.
  std::vector<DecodedBeat> finish();

 private:
  struct Run {
    int begin, end, cls, entry;
  };
  const BarPointerSpace& sp_;
  const RhythmModel& model_;
  std::vector<float> prev_, cur_, ll_, entry_best_;
  std::vector<std::uint8_t> back_;  // per frame, per entry: which arc won
  std::vector<int> entry_of_;       // the entry index of each beat-start state, or -1
  std::vector<Run> runs_;
  size_t frames_ = 0;
  float top_ = 0.0f;
};

std::vector<DecodedBeat> bar_pointer_decode(const BarPointerSpace& space, const RhythmModel& model,
                                            const std::vector<FluxFrame>& frames);

}  // namespace d2m
