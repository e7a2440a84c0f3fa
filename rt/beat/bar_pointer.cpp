#include "bar_pointer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rt/core/error.hpp"

namespace d2m {

namespace {
double log_tempo_prior(const BarPointerConfig& c, double bpm) {
  const double o = std::log2(bpm / c.prior_bpm) / c.prior_octaves;
  return -0.5 * o * o;
}
// Tempo transitions less likely than this are left out: the transition matrix stays sparse.
constexpr double kMinLogTransition = -14.0;
}  // namespace

BarPointerSpace::BarPointerSpace(const BarPointerConfig& c, const RhythmModel& model) : cfg_(c), cells_(model.cells()) {
  const int cells = cells_;
  if (!(c.frame_rate > 0) || !(c.min_bpm > 0) || !(c.max_bpm > c.min_bpm) || !(c.transition_lambda > 0))
    throw InputError("bar pointer: bad tempo range or transition lambda");
  pmin_ = std::max(2, static_cast<int>(std::floor(60.0 * c.frame_rate / c.max_bpm)));
  pmax_ = static_cast<int>(std::ceil(60.0 * c.frame_rate / c.min_bpm));
  if (model.classes() > 256) throw InputError("rhythm model: more than 256 observation classes");
  std::vector<const RhythmModel::Meter*> meter_of_block;
  for (const RhythmModel::Meter& m : model.meters())
    for (int p = pmin_; p <= pmax_; ++p) {
      blocks_.push_back({m.beats, p, states_, m.beats * p});
      meter_of_block.push_back(&m);
      states_ += m.beats * p;
    }
  class_.resize(static_cast<size_t>(states_));
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const Block& b = blocks_[i];
    for (int j = 0; j < b.length; ++j) {
      const int beat = j / b.period, pos = j % b.period;
      const int kind = meter_of_block[i]->kinds[static_cast<size_t>(beat)];
      class_[static_cast<size_t>(b.offset + j)] = static_cast<std::uint8_t>(kind * cells + pos * cells / b.period);
    }
  }
  for (int st = 0; st < states_; ++st)
    if (runs_.empty() || runs_.back().cls != class_[static_cast<size_t>(st)] || st == blocks_[static_cast<size_t>(block_of(st))].offset)
      runs_.push_back({st, st + 1, class_[static_cast<size_t>(st)]});
    else
      runs_.back().end = st + 1;
  // Start: the tempo prior over blocks, meters alike, uniform over positions.
  double z = 0;
  for (const Block& b : blocks_) z += std::exp(log_tempo_prior(c, bpm_of_period(b.period)));
  init_log_.resize(static_cast<size_t>(states_));
  for (const Block& b : blocks_)
    std::fill_n(init_log_.begin() + b.offset, b.length,
                static_cast<float>(log_tempo_prior(c, bpm_of_period(b.period)) - std::log(z) - std::log(b.length)));
  // Beat ends: the last state of beat k of (m', p) leads to the first of beat k + 1 of (m, q), where
  // m = m' except at a bar end. Each source's outgoing probabilities sum to one.
  const int nb = static_cast<int>(blocks_.size());
  const int np = pmax_ - pmin_ + 1;
  std::vector<std::vector<Arc>> into(static_cast<size_t>(states_));
  for (int s = 0; s < nb; ++s) {
    const Block& from = blocks_[static_cast<size_t>(s)];
    const int meter_first = s - (from.period - pmin_);  // the first block of this meter
    for (int beat = 0; beat < from.meter; ++beat) {
      const int exit = from.offset + (beat + 1) * from.period - 1;
      const bool bar_end = beat + 1 == from.meter;
      std::vector<std::pair<int, double>> out;  // (entry state, log p)
      double sum = 0;
      for (int d = meter_first; d < meter_first + np; ++d) {
        const Block& to = blocks_[static_cast<size_t>(d)];
        double lp = -c.transition_lambda * std::abs(static_cast<double>(to.period) / from.period - 1.0);
        if (lp < kMinLogTransition) continue;
        out.emplace_back(to.offset + (bar_end ? 0 : (beat + 1) * to.period), lp);
      }
      if (bar_end && c.meter_change > 0)
        for (int d = 0; d < nb; ++d) {  // another meter, at the same tempo
          const Block& to = blocks_[static_cast<size_t>(d)];
          if (to.meter != from.meter && to.period == from.period)
            out.emplace_back(to.offset, std::log(c.meter_change));
        }
      for (auto& o : out) sum += std::exp(o.second);
      for (auto [e, lp] : out) {
        // The tempo preference is a cost per beat, outside the normalisation: normalised, it would only
        // tilt each step among neighbouring tempi and never weigh one tempo octave against another.
        const int to_block = block_of(e);
        const double l = lp - std::log(sum) + c.prior_weight * log_tempo_prior(c, bpm_of_period(blocks_[static_cast<size_t>(to_block)].period));
        into[static_cast<size_t>(e)].push_back({exit, static_cast<float>(l), static_cast<float>(std::exp(l))});
      }
    }
  }
  for (int b = 0; b < nb; ++b) {
    const Block& blk = blocks_[static_cast<size_t>(b)];
    for (int beat = 0; beat < blk.meter; ++beat) {
      const int st = blk.offset + beat * blk.period;
      auto& v = into[static_cast<size_t>(st)];
      if (v.size() > 255) throw InputError("bar pointer: too many tempo transitions into one state");
      entries_.push_back({st, b, beat, static_cast<int>(arcs_.size()), static_cast<int>(arcs_.size() + v.size())});
      arcs_.insert(arcs_.end(), v.begin(), v.end());
    }
  }
}

int BarPointerSpace::block_of(int state) const {
  const auto it = std::upper_bound(blocks_.begin(), blocks_.end(), state, [](int s, const Block& b) { return s < b.offset; });
  return static_cast<int>(it - blocks_.begin()) - 1;
}

BarPointerViterbi::BarPointerViterbi(const BarPointerSpace& sp, const RhythmModel& model)
    : sp_(sp), model_(model), prev_(static_cast<size_t>(sp.states())), cur_(prev_.size()), ll_(static_cast<size_t>(model.classes())),
      entry_best_(sp.entries().size()), entry_of_(prev_.size(), -1) {
  if (model.cells() != sp.cells()) throw InputError("rhythm model and state space disagree on cells per beat");
  const auto& entries = sp.entries();
  for (size_t e = 0; e < entries.size(); ++e) entry_of_[static_cast<size_t>(entries[e].state)] = static_cast<int>(e);
  // The space's runs of one class, cut where a beat begins too, so that each run's states but its first
  // come from their left neighbour, and the first from its left neighbour or, where a beat begins, from
  // the best arc.
  for (const auto& r : sp.runs()) {
    int b = r.begin;
    for (int st = r.begin + 1; st < r.end; ++st)
      if (entry_of_[static_cast<size_t>(st)] >= 0) runs_.push_back({b, st, r.cls, entry_of_[static_cast<size_t>(b)]}), b = st;
    runs_.push_back({b, r.end, r.cls, entry_of_[static_cast<size_t>(b)]});
  }
}

void BarPointerViterbi::push(const FluxFrame& frame) {
  const auto kappa = static_cast<float>(sp_.config().observation_weight);
  model_.log_likelihoods(frame, ll_.data());
  for (auto& v : ll_) v *= kappa;
  const size_t ne = entry_best_.size();
  back_.resize(back_.size() + ne);
  if (frames_++ == 0) {
    for (size_t s = 0; s < prev_.size(); ++s) prev_[s] = sp_.initial_log()[s] + ll_[sp_.classes()[s]];
    return;
  }
  // One pass over the states: advance within the beat, add the observation, and find the best score;
  // `top_` (the previous step's best) is taken off on the way, so that the scores stay near zero and
  // float precision lasts any length of song.
  const auto& entries = sp_.entries();
  const auto& arcs = sp_.arcs();
  std::uint8_t* bk = &back_[back_.size() - ne];
  for (size_t e = 0; e < ne; ++e) {
    float best = -std::numeric_limits<float>::infinity();
    int arg = 0;
    for (int a = entries[e].arc_begin; a < entries[e].arc_end; ++a) {
      const float v = (prev_[static_cast<size_t>(arcs[static_cast<size_t>(a)].from)] - top_) + arcs[static_cast<size_t>(a)].log_p;
      if (v > best) best = v, arg = a - entries[e].arc_begin;
    }
    entry_best_[e] = best;
    bk[e] = static_cast<std::uint8_t>(arg);
  }
  const float top = top_;
  float next_top = -std::numeric_limits<float>::infinity();
  for (const auto& r : runs_) {
    const float l = ll_[static_cast<size_t>(r.cls)];
    int s = r.begin;
    float m = -std::numeric_limits<float>::infinity();
    if (r.entry >= 0) m = cur_[static_cast<size_t>(s)] = entry_best_[static_cast<size_t>(r.entry)] + l, ++s;
    const float* from = prev_.data() + s - 1;
    float* to = cur_.data() + s;
    for (int k = 0; k < r.end - s; ++k) {
      to[k] = (from[k] - top) + l;
      m = std::max(m, to[k]);
    }
    next_top = std::max(next_top, m);
  }
  top_ = next_top;
  std::swap(prev_, cur_);
}

std::vector<DecodedBeat> BarPointerViterbi::finish() {
  std::vector<DecodedBeat> beats;
  const size_t n = frames_;
  if (n == 0) return beats;
  if (n > 1)
    for (auto& v : prev_) v -= top_;
  const auto& blocks = sp_.blocks();
  const auto& entries = sp_.entries();
  const auto& arcs = sp_.arcs();
  const size_t ne = entries.size();
  int s = static_cast<int>(std::max_element(prev_.begin(), prev_.end()) - prev_.begin());
  std::vector<DecodedBeat> rev;
  for (size_t t = n; t-- > 0;) {
    const auto& blk = blocks[static_cast<size_t>(sp_.block_of(s))];
    const int j = s - blk.offset;
    if (j % blk.period == 0) rev.push_back({static_cast<int>(t), j / blk.period + 1, blk.meter, sp_.bpm_of_period(blk.period)});
    if (t == 0) break;
    const int e = entry_of_[static_cast<size_t>(s)];
    s = e >= 0 ? arcs[static_cast<size_t>(entries[static_cast<size_t>(e)].arc_begin + back_[t * ne + static_cast<size_t>(e)])].from : s - 1;
  }
  beats.assign(rev.rbegin(), rev.rend());
  back_.clear();
  back_.shrink_to_fit();
  return beats;
}

std::vector<DecodedBeat> bar_pointer_decode(const BarPointerSpace& sp, const RhythmModel& model, const std::vector<FluxFrame>& frames) {
  BarPointerViterbi v(sp, model);
  v.reserve(frames.size());
  for (const auto& f : frames) v.push(f);
  return v.finish();
}

}  // namespace d2m
