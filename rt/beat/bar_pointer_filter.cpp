#include "bar_pointer_filter.hpp"

#include <algorithm>
#include <cmath>

namespace d2m {

BarPointerFilter::BarPointerFilter(const BarPointerSpace& space, const RhythmModel& model, double reset_probability)
    : space_(space), model_(model), reset_(reset_probability), change_(model, space.min_period(), space.max_period()) {
  const auto ns = static_cast<size_t>(space.states());
  prev_.assign(ns, 0.0f);
  cur_.assign(ns, 0.0f);
  init_.resize(ns);
  double z = 0;
  for (size_t s = 0; s < ns; ++s) z += std::exp(static_cast<double>(space.initial_log()[s]));
  for (size_t s = 0; s < ns; ++s) init_[s] = static_cast<float>(std::exp(static_cast<double>(space.initial_log()[s])) / z);
  ll_.assign(static_cast<size_t>(model.classes()), 0.0f);
  lik_.assign(ll_.size(), 0.0f);
  const auto& blocks = space.blocks();
  block_mass_.assign(blocks.size(), 0.0f);
  // Runs never cross a block's start, and beat starts are listed block by block (BarPointerSpace).
  const auto& runs = space.runs();
  const auto& entries = space.entries();
  size_t r = 0, e = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    block_runs_.push_back(static_cast<int>(r));
    block_entries_.push_back(static_cast<int>(e));
    while (r < runs.size() && runs[r].begin < blocks[b].offset + blocks[b].length) ++r;
    while (e < entries.size() && static_cast<size_t>(entries[e].block) == b) ++e;
  }
  block_runs_.push_back(static_cast<int>(r));
  block_entries_.push_back(static_cast<int>(e));
  const auto stride = static_cast<size_t>(space.max_period()) + 1;
  change_factor_.assign(static_cast<size_t>(model.kinds()) * stride, 1.0f);
  for (const auto& a : space.arcs()) {
    const auto& blk = blocks[static_cast<size_t>(space.block_of(a.from))];
    const int kind = space.classes()[static_cast<size_t>(a.from)] / model.cells();
    arc_change_.push_back(kind * static_cast<int>(stride) + blk.period);
  }
  // Slices of about equal numbers of states.
  size_t b = 0;
  for (int k = 1; k <= kSlices; ++k) {
    const long upto = static_cast<long>(ns) * k / kSlices;
    while (b < blocks.size() && blocks[b].offset + blocks[b].length <= upto) ++b;
    slice_end_.push_back(k == kSlices ? blocks.size() : b);
  }
  reset();
}

void BarPointerFilter::reset() {
  cur_ = init_;
  std::fill(prev_.begin(), prev_.end(), 0.0f);
  total_ = 1;
  slice_ = kSlices;
  std::fill(block_mass_.begin(), block_mass_.end(), 0.0f);
  change_.reset();
  std::fill(change_factor_.begin(), change_factor_.end(), 1.0f);
}

void BarPointerFilter::begin(const FluxFrame& f, const Chroma* chroma) {
  complete();  // a frame left unfinished is finished first (before ll_ is overwritten)
  model_.log_likelihoods(f, ll_.data());
  begin_scored(ll_.data(), chroma);
}

void BarPointerFilter::begin_scored(const float* ll, const Chroma* chroma) {
  complete();  // a frame left unfinished is finished first
  if (ll != ll_.data()) std::copy(ll, ll + ll_.size(), ll_.begin());
  std::swap(prev_, cur_);
  // The previous frame's normalisation (with the start distribution mixed in when asked), applied where
  // it is read. Hypotheses below 1e-30 are dropped: denormal floats would slow every later step many
  // times over.
  keep_ = total_ > 1e-30 ? static_cast<float>((1.0 - reset_) / total_) : 0.0f;
  mix_ = total_ > 1e-30 ? static_cast<float>(reset_) : 1.0f;
  total_ = 0;
  // Observation likelihoods relative to the best class, so that nothing underflows before normalising.
  const float top = *std::max_element(ll_.begin(), ll_.end());
  const auto kappa = static_cast<float>(space_.config().observation_weight);
  for (size_t k = 0; k < ll_.size(); ++k) lik_[k] = std::exp(std::max(-80.0f, kappa * (ll_[k] - top)));
  // A beat that ended at the frame before is weighed for its chord change as it hands over to the next
  // (the chroma through that frame), as the Viterbi weighs it.
  if (chroma != nullptr && model_.has_beat_change()) {
    const int stride = space_.max_period() + 1;
    for (int k = 0; k < model_.kinds(); ++k)
      for (int p = space_.min_period(); p <= space_.max_period(); ++p)
        change_factor_[static_cast<size_t>(k * stride + p)] = static_cast<float>(std::exp(std::clamp(change_.log_ratio(k, p), -30.0, 30.0)));
    change_.push(*chroma);
  }
  slice_ = 0;
}

bool BarPointerFilter::advance() {
  if (slice_ >= kSlices) return false;
  run_blocks(slice_ == 0 ? 0 : slice_end_[static_cast<size_t>(slice_ - 1)], slice_end_[static_cast<size_t>(slice_)]);
  if (++slice_ == kSlices) {
    const float z = total_ > 0 ? static_cast<float>(1.0 / total_) : 0.0f;
    for (auto& m : block_mass_) m *= z;
  }
  return true;
}

void BarPointerFilter::run_blocks(size_t first, size_t end) {
  // Without a share of the start mixed in (the default) the start distribution is not read at all, and
  // without the model's beat-level part no arc is weighed for it.
  const bool change = model_.has_beat_change();
  if (mix_ == 0.0f) change ? run_blocks<false, true>(first, end) : run_blocks<false, false>(first, end);
  else change ? run_blocks<true, true>(first, end) : run_blocks<true, false>(first, end);
}

template <bool kMix, bool kChange>
void BarPointerFilter::run_blocks(size_t first, size_t end) {
  const auto& blocks = space_.blocks();
  const auto& entries = space_.entries();
  const auto& arcs = space_.arcs();
  const auto& runs = space_.runs();
  const float keep = keep_, mix = mix_;
  const auto norm = [&](size_t s) {
    const float v = kMix ? keep * prev_[s] + mix * init_[s] : keep * prev_[s];
    return v > 1e-30f ? v : 0.0f;
  };
  for (size_t bi = first; bi < end; ++bi) {
    const auto& b = blocks[bi];
    // Within a beat the position advances one state a frame ...
    float* c = cur_.data() + b.offset;
    c[0] = 0.0f;
    for (int j = 0; j + 1 < b.length; ++j) c[j + 1] = norm(static_cast<size_t>(b.offset + j));
    // ... and a beat starts from the ends of beats of any tempo near its own (four partial sums: one
    // chain of additions would wait on itself at every arc).
    const auto in = [&](int a) {
      const auto i = static_cast<size_t>(a);
      const float v = norm(static_cast<size_t>(arcs[i].from)) * arcs[i].p;
      return kChange ? v * change_factor_[static_cast<size_t>(arc_change_[i])] : v;
    };
    for (int ei = block_entries_[bi]; ei < block_entries_[bi + 1]; ++ei) {
      const auto& e = entries[static_cast<size_t>(ei)];
      float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
      int a = e.arc_begin;
      for (; a + 4 <= e.arc_end; a += 4) s0 += in(a), s1 += in(a + 1), s2 += in(a + 2), s3 += in(a + 3);
      for (; a < e.arc_end; ++a) s0 += in(a);
      cur_[static_cast<size_t>(e.state)] = (s0 + s1) + (s2 + s3);
    }
    // Each run of one class multiplied by its likelihood, then the block summed in a second, vectorised
    // pass over its states (still in cache): runs are a few states long, and summing them one by one
    // would chain every run's sum onto the one before.
    for (int r = block_runs_[bi]; r < block_runs_[bi + 1]; ++r) {
      const auto& run = runs[static_cast<size_t>(r)];
      const float l = lik_[static_cast<size_t>(run.cls)];
      for (int s = run.begin; s < run.end; ++s) cur_[static_cast<size_t>(s)] *= l;
    }
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int s = 0;
    for (; s + 8 <= b.length; s += 8)
      for (int k = 0; k < 8; ++k) acc[k] += c[s + k];
    for (; s < b.length; ++s) acc[0] += c[s];
    const float m = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    block_mass_[bi] = m;
    total_ += m;
  }
}

}  // namespace d2m
