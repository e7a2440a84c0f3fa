#include "bar_pointer_filter.hpp"

#include <algorithm>
#include <cmath>

namespace d2m {

BarPointerFilter::BarPointerFilter(const BarPointerSpace& space, const RhythmModel& model, double reset_probability)
    : space_(space), model_(model), reset_(reset_probability) {
  const auto ns = static_cast<size_t>(space.states());
  prev_.assign(ns, 0.0f);
  cur_.assign(ns, 0.0f);
  init_.resize(ns);
  double z = 0;
  for (size_t s = 0; s < ns; ++s) z += std::exp(static_cast<double>(space.initial_log()[s]));
  for (size_t s = 0; s < ns; ++s) init_[s] = static_cast<float>(std::exp(static_cast<double>(space.initial_log()[s])) / z);
  ll_.assign(static_cast<size_t>(model.classes()), 0.0f);
  lik_.assign(ll_.size(), 0.0f);
  block_mass_.assign(space.blocks().size(), 0.0f);
  // Runs never cross a block's start (BarPointerSpace), so each block's runs are consecutive.
  const auto& runs = space.runs();
  size_t r = 0;
  for (const auto& b : space.blocks()) {
    block_runs_.push_back(static_cast<int>(r));
    while (r < runs.size() && runs[r].begin < b.offset + b.length) ++r;
  }
  block_runs_.push_back(static_cast<int>(r));
  reset();
}

void BarPointerFilter::reset() {
  cur_ = init_;
  std::fill(prev_.begin(), prev_.end(), 0.0f);
}

void BarPointerFilter::step(const FluxFrame& f) {
  std::swap(prev_, cur_);
  const auto& blocks = space_.blocks();
  for (const auto& b : blocks) {
    cur_[static_cast<size_t>(b.offset)] = 0.0f;
    std::copy(prev_.begin() + b.offset, prev_.begin() + b.offset + b.length - 1, cur_.begin() + b.offset + 1);
  }
  const auto& arcs = space_.arcs();
  // Four partial sums per beat start: one chain of additions would wait on itself at every arc.
  const auto in = [&](int a) { return prev_[static_cast<size_t>(arcs[static_cast<size_t>(a)].from)] * arcs[static_cast<size_t>(a)].p; };
  for (const auto& e : space_.entries()) {
    float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    int a = e.arc_begin;
    for (; a + 4 <= e.arc_end; a += 4) s0 += in(a), s1 += in(a + 1), s2 += in(a + 2), s3 += in(a + 3);
    for (; a < e.arc_end; ++a) s0 += in(a);
    cur_[static_cast<size_t>(e.state)] = (s0 + s1) + (s2 + s3);
  }
  // Observation likelihoods relative to the best class, so that nothing underflows before normalising.
  model_.log_likelihoods(f, ll_.data());
  const float top = *std::max_element(ll_.begin(), ll_.end());
  const auto kappa = static_cast<float>(space_.config().observation_weight);
  for (size_t k = 0; k < ll_.size(); ++k) lik_[k] = std::exp(std::max(-80.0f, kappa * (ll_[k] - top)));
  // Per block: each run of one class multiplied by its likelihood, then the block summed in a second,
  // vectorised pass over its states (still in cache). Runs are a few states long: summing them one by one
  // would chain every run's sum onto the one before.
  const auto& runs = space_.runs();
  double total = 0;
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    for (int r = block_runs_[bi]; r < block_runs_[bi + 1]; ++r) {
      const auto& run = runs[static_cast<size_t>(r)];
      const float l = lik_[static_cast<size_t>(run.cls)];
      for (int s = run.begin; s < run.end; ++s) cur_[static_cast<size_t>(s)] *= l;
    }
    const float* v = cur_.data() + blocks[bi].offset;
    const int n = blocks[bi].length;
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int s = 0;
    for (; s + 8 <= n; s += 8)
      for (int k = 0; k < 8; ++k) acc[k] += v[s + k];
    for (; s < n; ++s) acc[0] += v[s];
    const float m = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    block_mass_[bi] = m;
    total += m;
  }
  // Normalise (with the start distribution mixed in when asked); hypotheses below 1e-30 are dropped:
  // denormal floats would slow every later step many times over.
  const float keep = total > 1e-30 ? static_cast<float>((1.0 - reset_) / total) : 0.0f;
  const float mix = total > 1e-30 ? static_cast<float>(reset_) : 1.0f;
  if (mix == 0.0f) {
    for (auto& v : cur_) {
      v *= keep;
      v = v > 1e-30f ? v : 0.0f;
    }
    for (auto& m : block_mass_) m *= keep;
  } else {
    for (size_t b2 = 0; b2 < blocks.size(); ++b2) {
      const auto& b = blocks[b2];
      double m = 0;
      for (int j = b.offset; j < b.offset + b.length; ++j) {
        const auto st = static_cast<size_t>(j);
        const float v = keep * cur_[st] + mix * init_[st];
        cur_[st] = v > 1e-30f ? v : 0.0f;
        m += cur_[st];
      }
      block_mass_[b2] = static_cast<float>(m);
    }
  }
}

}  // namespace d2m
