#pragma once
// Forward filtering of the bar-pointer state space (rt/beat/bar_pointer.hpp), one feature frame at a
// time: the live half of the one beat model (offline decodes the same space by Viterbi). The posterior
// over every (meter, tempo, position) is kept, so competing tempo octaves, phases and meters stay alive
// until the evidence separates them. A share of the initial distribution can be mixed back in every
// frame (reset_probability), so that a hypothesis the filter has dropped can grow back.
//
// A frame's work can be cut into slices (begin(), then advance() slice by slice), so that an audio
// callback of a few dozen samples does a share of it instead of the whole step in one period. Each slice
// is a run of whole blocks: it reads the previous frame's posterior, which no slice writes.
//
// All memory is allocated at construction; no call allocates, and the work of a frame is a fixed number
// of passes over the states.
#include <vector>

#include "bar_pointer.hpp"

namespace d2m {

class BarPointerFilter {
 public:
  static constexpr int kSlices = 8;

  BarPointerFilter(const BarPointerSpace& space, const RhythmModel& model, double reset_probability = 0.0);
  void reset();
  // A frame in slices: begin() takes its observation; advance() does the next slice and says whether
  // one was left; complete() does the rest. The posterior is the new frame's once all are done.
  // `chroma` (BandFlux::chroma() of the same frame) feeds the model's beat-level part, when it has one.
  void begin(const FluxFrame& f, const Chroma* chroma = nullptr);
  // The same with the frame's log-likelihoods under each of the model's classes given (from the beat
  // network's activations: rt/beat/beat_activation_model.hpp).
  void begin_scored(const float* log_likelihoods, const Chroma* chroma = nullptr);
  bool advance();
  void complete() {
    while (advance()) {
    }
  }

  const BarPointerSpace& space() const { return space_; }
  // The posterior after the latest complete frame, up to a constant factor (the normalisation is folded
  // into the next frame's first pass over the states): ratios of it are the posterior's.
  const std::vector<float>& posterior() const { return cur_; }
  // Its marginal over blocks (meter, period), normalised (sums to one).
  const std::vector<float>& block_mass() const { return block_mass_; }

 private:
  void run_blocks(size_t first, size_t end);
  template <bool kMix, bool kChange>
  void run_blocks(size_t first, size_t end);

  const BarPointerSpace& space_;
  const RhythmModel& model_;
  double reset_;
  std::vector<float> prev_, cur_, init_, ll_, lik_, block_mass_;
  std::vector<int> block_runs_;     // block b's runs are space_.runs()[block_runs_[b] .. block_runs_[b + 1])
  std::vector<int> block_entries_;  // and its beat starts space_.entries()[block_entries_[b] .. block_entries_[b + 1])
  std::vector<size_t> slice_end_;   // slice k is blocks [slice_end_[k - 1], slice_end_[k])
  int slice_ = kSlices;             // the next slice of the current frame
  double total_ = 1;                // the sum of cur_ (accumulated by the slices)
  float keep_ = 1, mix_ = 0;        // the previous frame's normalisation, applied as it is read
  // The beat-level part: per (kind, period) of a beat that ended at the frame before, its factor
  // (kinds x (max period + 1), all one without the part), and per arc the index of its beat's.
  BeatChange change_;
  std::vector<float> change_factor_;
  std::vector<int> arc_change_;
};

}  // namespace d2m
