#pragma once
// Forward filtering of the bar-pointer state space (rt/beat/bar_pointer.hpp), one feature frame at a
// time: the live half of the one beat model (offline decodes the same space by Viterbi). The posterior
// over every (meter, tempo, position) is kept, so competing tempo octaves, phases and meters stay alive
// until the evidence separates them. A share of the initial distribution can be mixed back in every
// frame (reset_probability), so that a hypothesis the filter has dropped can grow back.
//
// All memory is allocated at construction; step() allocates nothing and its work is a fixed number of
// passes over the states.
#include <vector>

#include "bar_pointer.hpp"

namespace d2m {

class BarPointerFilter {
 public:
  BarPointerFilter(const BarPointerSpace& space, const RhythmModel& model, double reset_probability = 0.0);
  void reset();
  void step(const FluxFrame& f);

  const BarPointerSpace& space() const { return space_; }
  // The posterior after the latest step (sums to one).
  const std::vector<float>& posterior() const { return cur_; }
  // Its marginal over blocks (meter, period), computed by step().
  const std::vector<float>& block_mass() const { return block_mass_; }

 private:
  const BarPointerSpace& space_;
  const RhythmModel& model_;
  double reset_;
  std::vector<float> prev_, cur_, init_, ll_, lik_, block_mass_;
  std::vector<int> block_runs_;  // block b's runs are space_.runs()[block_runs_[b] .. block_runs_[b + 1])
};

}  // namespace d2m
