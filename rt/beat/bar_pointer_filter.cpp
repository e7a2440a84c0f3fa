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
  for (const auto& e : space_.entries()) {
    float s = 0;
    for (int a = e.arc_begin; a < e.arc_end; ++a) s += prev_[static_cast<size_t>(arcs[static_cast<size_t>(a)].from)] * arcs[static_cast<size_t>(a)].p;
    cur_[static_cast<size_t>(e.state)] = s;
  }
  // Observation likelihoods relative to the best class, so that nothing underflows before normalising.
  model_.log_likelihoods(f, ll_.data());
  const float top = *std::max_element(ll_.begin(), ll_.end());
  const auto kappa = static_cast<float>(space_.config().observation_weight);
  for (size_t k = 0; k < ll_.size(); ++k) lik_[k] = std::exp(std::max(-80.0f, kappa * (ll_[k] - top)));
  const auto& cls = space_.classes();
  double sum = 0;
  for (size_t s = 0; s < cur_.size(); ++s) {
    cur_[s] *= lik_[cls[s]];
    sum += cur_[s];
  }
  const float keep = sum > 1e-30 ? static_cast<float>((1.0 - reset_) / sum) : 0.0f;
  const float mix = sum > 1e-30 ? static_cast<float>(reset_) : 1.0f;
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    const auto& b = blocks[bi];
    double m = 0;
    for (int j = b.offset; j < b.offset + b.length; ++j) {
      const auto s = static_cast<size_t>(j);
      // Hypotheses below 1e-30 are dropped: denormal floats would slow every later step many times over.
      const float v = keep * cur_[s] + mix * init_[s];
      cur_[s] = v > 1e-30f ? v : 0.0f;
      m += cur_[s];
    }
    block_mass_[bi] = static_cast<float>(m);
  }
}

}  // namespace d2m
