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
  for (const Block& b : blocks_)
    for (int st = b.offset; st < b.offset + b.length; ++st)
      if (st == b.offset || runs_.back().cls != class_[static_cast<size_t>(st)])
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
  // The arcs into each beat start, by the beat's index in entries_ (block by block, beat by beat).
  std::vector<int> first_entry(static_cast<size_t>(nb) + 1, 0);
  for (int b = 0; b < nb; ++b) first_entry[static_cast<size_t>(b) + 1] = first_entry[static_cast<size_t>(b)] + blocks_[static_cast<size_t>(b)].meter;
  std::vector<std::vector<Arc>> into(static_cast<size_t>(first_entry.back()));
  for (int s = 0; s < nb; ++s) {
    const Block& from = blocks_[static_cast<size_t>(s)];
    const int meter_first = s - (from.period - pmin_);  // the first block of this meter
    for (int beat = 0; beat < from.meter; ++beat) {
      const int exit = from.offset + (beat + 1) * from.period - 1;
      const bool bar_end = beat + 1 == from.meter;
      struct Out {
        int block, entry;  // the beat start's block, and its index in entries_
        double log_p;
      };
      std::vector<Out> out;
      double sum = 0;
      for (int d = meter_first; d < meter_first + np; ++d) {
        const Block& to = blocks_[static_cast<size_t>(d)];
        double lp = -c.transition_lambda * std::abs(static_cast<double>(to.period) / from.period - 1.0);
        if (lp < kMinLogTransition) continue;
        out.push_back({d, first_entry[static_cast<size_t>(d)] + (bar_end ? 0 : beat + 1), lp});
      }
      if (bar_end && c.meter_change > 0)
        for (int d = 0; d < nb; ++d) {  // another meter, at the same tempo
          const Block& to = blocks_[static_cast<size_t>(d)];
          if (to.meter != from.meter && to.period == from.period)
            out.push_back({d, first_entry[static_cast<size_t>(d)], std::log(c.meter_change)});
        }
      for (const Out& o : out) sum += std::exp(o.log_p);
      for (const Out& o : out) {
        // The tempo preference is a cost per beat, outside the normalisation: normalised, it would only
        // tilt each step among neighbouring tempi and never weigh one tempo octave against another.
        const double l = o.log_p - std::log(sum) + c.prior_weight * log_tempo_prior(c, bpm_of_period(blocks_[static_cast<size_t>(o.block)].period));
        into[static_cast<size_t>(o.entry)].push_back({exit, static_cast<float>(l), static_cast<float>(std::exp(l))});
      }
    }
  }
  for (int b = 0; b < nb; ++b) {
    const Block& blk = blocks_[static_cast<size_t>(b)];
    for (int beat = 0; beat < blk.meter; ++beat) {
      const int st = blk.offset + beat * blk.period;
      auto& v = into[static_cast<size_t>(first_entry[static_cast<size_t>(b)] + beat)];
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
    : sp_(sp), model_(model), entries_(sp.entries().size()), classes_(static_cast<size_t>(model.classes())), pairs_(0),
      mask_(0), ll_(classes_), initial_(entries_), ended_(entries_), change_(model, sp.min_period(), sp.max_period()) {
  if (model.cells() != sp.cells()) throw InputError("rhythm model and state space disagree on cells per beat");
  const auto& entries = sp.entries();
  const auto& blocks = sp.blocks();
  const auto& classes = sp.classes();
  std::vector<int> pair_index(classes_ * classes_, -1);
  std::vector<int> entry_of(static_cast<size_t>(sp.states()), -1);  // the beat starting at each state, or -1
  for (size_t e = 0; e < entries_; ++e) {
    const auto& en = entries[e];
    entry_of[static_cast<size_t>(en.state)] = static_cast<int>(e);
    const int period = blocks[static_cast<size_t>(en.block)].period;
    period_.push_back(period);
    initial_[e] = sp.initial_log()[static_cast<size_t>(en.state)];  // uniform within a block
    first_class_.push_back(classes[static_cast<size_t>(en.state)]);
    last_class_.push_back(classes[static_cast<size_t>(en.state + period - 1)]);
    meet_begin_.push_back(static_cast<int>(meets_.size()));
    for (int o = 1; o < period; ++o) {
      const int a = classes[static_cast<size_t>(en.state + o - 1)], b = classes[static_cast<size_t>(en.state + o)];
      if (a == b) continue;
      int& q = pair_index[static_cast<size_t>(a) * classes_ + static_cast<size_t>(b)];
      if (q < 0) q = static_cast<int>(pair_classes_.size()), pair_classes_.emplace_back(a, b);
      meets_.push_back({o, q});
    }
  }
  meet_begin_.push_back(static_cast<int>(meets_.size()));
  pairs_ = pair_classes_.size();
  for (const auto& a : sp.arcs()) {
    arc_log_p_.push_back(a.log_p);
    const auto& b = blocks[static_cast<size_t>(sp.block_of(a.from))];
    arc_beat_.push_back(entry_of[static_cast<size_t>(b.offset + (a.from - b.offset) / b.period * b.period)]);
  }
  size_t ring = 1;
  while (ring < static_cast<size_t>(sp.max_period()) + 2) ring *= 2;
  mask_ = ring - 1;
  sums_.assign(ring * classes_, 0.0);
  pair_diff_.assign(2 * ring * pairs_, 0.0);
  for (const Meet& m : meets_) meet_offset_.push_back((m.pos - 1) * static_cast<int>(pairs_) + m.pair);
  arc_score_.resize(arc_log_p_.size());
  began_.resize(ring * entries_);
  for (size_t r = 0; r < ring; ++r) std::copy(initial_.begin(), initial_.end(), began_.begin() + static_cast<long>(r * entries_));
  for (size_t e = 0; e < entries_; ++e) kind_.push_back(first_class_[e] / model.cells());
}

double BarPointerViterbi::along(size_t e, long t0, int upto) const {
  // The same sum as push() forms at a beat's end, cell by cell, for a beat not yet ended.
  double v = began_[slot(t0) * entries_ + e];
  int begin = 0, cls = first_class_[e];
  const auto add = [&](int end) {  // the cell [begin, end) of class cls
    v += sums_[slot(t0 + std::min(end - 1, upto)) * classes_ + static_cast<size_t>(cls)] - sums_[slot(t0 + begin - 1) * classes_ + static_cast<size_t>(cls)];
  };
  for (int m = meet_begin_[e]; m < meet_begin_[e + 1] && meets_[static_cast<size_t>(m)].pos <= upto; ++m) {
    add(meets_[static_cast<size_t>(m)].pos);
    begin = meets_[static_cast<size_t>(m)].pos;
    cls = pair_classes_[static_cast<size_t>(meets_[static_cast<size_t>(m)].pair)].second;
  }
  add(upto + 1);
  return v;
}

void BarPointerViterbi::push(const FluxFrame& frame, const Chroma* chroma) {
  model_.log_likelihoods(frame, ll_.data());
  push_scored(ll_.data(), chroma);
}

void BarPointerViterbi::push_scored(const float* ll, const Chroma* chroma) {
  const auto kappa = static_cast<float>(sp_.config().observation_weight);
  const long t = frames_++;
  const bool change = model_.has_beat_change() && chroma != nullptr;
  {
    double* sum = &sums_[slot(t) * classes_];
    const double* before = &sums_[slot(t - 1) * classes_];
    // A log-likelihood that is not a finite number (a frame of NaN samples) counts as very unlikely: an
    // infinity in a running sum would make every difference across it NaN.
    for (size_t c = 0; c < classes_; ++c) {
      const float l = ll[c] * kappa;
      sum[c] = before[c] + (l > -1e30f && l < 1e30f ? static_cast<double>(l) : -1e30);
    }
    double* diff = &pair_diff_[slot(t) * pairs_];
    double* twin = diff + (mask_ + 1) * pairs_;
    for (size_t q = 0; q < pairs_; ++q) twin[q] = diff[q] = sum[pair_classes_[q].first] - sum[pair_classes_[q].second];
  }
  back_.resize(back_.size() + entries_);
  double* began_now = &began_[slot(t) * entries_];
  if (t == 0) {
    std::copy(initial_.begin(), initial_.end(), began_now);
    if (change) change_.push(*chroma);
    return;
  }
  // Every beat's score where it ended at t - 1: where it began, plus its first class's sum to its last
  // class's, with the pairs' differences where one cell gives way to the next. Four partial sums: the
  // additions of one beat are independent, and one chain of them would wait on each other.
  const double* last = &sums_[slot(t - 1) * classes_];
  for (size_t e = 0; e < entries_; ++e) {
    const long t0 = t - period_[e];
    double v0 = began_[slot(t0) * entries_ + e], v1 = last[last_class_[e]];
    double v2 = -sums_[slot(t0 - 1) * classes_ + static_cast<size_t>(first_class_[e])], v3 = 0.0;
    // The beat's rows of differences run on from t0's without wrapping: the ring is stored twice over.
    const double* rows = &pair_diff_[slot(t0) * pairs_];
    const int* off = meet_offset_.data() + meet_begin_[e];
    const int n = meet_begin_[e + 1] - meet_begin_[e];
    const auto diff = [&](int m) { return rows[off[m]]; };
    int m = 0;
    for (; m + 4 <= n; m += 4) v0 += diff(m), v1 += diff(m + 1), v2 += diff(m + 2), v3 += diff(m + 3);
    for (; m < n; ++m) v0 += diff(m);
    ended_[e] = (v0 + v1) + (v2 + v3);
  }
  // A beat that ended at t - 1 is weighed for its chord change once, there (the chroma through t - 1).
  if (change) {
    for (size_t e = 0; e < entries_; ++e) ended_[e] += change_.log_ratio(kind_[e], period_[e]);
    change_.push(*chroma);
  }
  // Then each beat start's best arc from those ends: every arc's score first (no chain of maxima to
  // wait on), then per beat start the best and the first arc that has it.
  const auto& entries = sp_.entries();
  for (size_t a = 0; a < arc_score_.size(); ++a) arc_score_[a] = ended_[static_cast<size_t>(arc_beat_[a])] + arc_log_p_[a];
  std::uint8_t* bk = &back_[back_.size() - entries_];
  for (size_t e = 0; e < entries_; ++e) {
    const double* v = arc_score_.data() + entries[e].arc_begin;
    const int n = entries[e].arc_end - entries[e].arc_begin;  // at least one: the same tempo
    double b0 = v[0], b1 = v[0], b2 = v[0], b3 = v[0];
    int a = 0;
    for (; a + 4 <= n; a += 4) b0 = std::max(b0, v[a]), b1 = std::max(b1, v[a + 1]), b2 = std::max(b2, v[a + 2]), b3 = std::max(b3, v[a + 3]);
    for (; a < n; ++a) b0 = std::max(b0, v[a]);
    const double top = std::max(std::max(b0, b1), std::max(b2, b3));
    // The first arc that has it, without a branch per arc (where it stops would be mispredicted).
    int arg = n - 1;
    for (int k = n - 2; k >= 0; --k) arg = v[k] == top ? k : arg;
    began_now[e] = top;
    bk[e] = static_cast<std::uint8_t>(arg);
  }
}

std::vector<DecodedBeat> BarPointerViterbi::finish() {
  std::vector<DecodedBeat> beats;
  if (frames_ == 0) return beats;
  const auto& blocks = sp_.blocks();
  const auto& entries = sp_.entries();
  const auto& arcs = sp_.arcs();
  // Where the path ends: every state's score at the last frame, the first best in state order (the
  // beats and their positions run in state order).
  const long last = frames_ - 1;
  double best = -std::numeric_limits<double>::infinity();
  size_t end_beat = 0;
  int end_pos = 0;
  for (size_t e = 0; e < entries_; ++e)
    for (int o = 0; o < period_[e]; ++o) {
      const double v = along(e, last - o, o);
      if (v > best) best = v, end_beat = e, end_pos = o;
    }
  // Back: a beat began `pos` frames before; it was entered by the arc recorded then, from the end of
  // the beat before.
  std::vector<DecodedBeat> rev;
  long t = last;
  size_t e = end_beat;
  int pos = end_pos;
  for (;;) {
    const long began_at = t - pos;
    if (began_at < 0) break;  // the path began mid-beat
    const auto& en = entries[e];
    const auto& blk = blocks[static_cast<size_t>(en.block)];
    rev.push_back({static_cast<int>(began_at), en.beat + 1, blk.meter, sp_.bpm_of_period(blk.period)});
    if (began_at == 0) break;
    const auto a = static_cast<size_t>(en.arc_begin + back_[static_cast<size_t>(began_at) * entries_ + e]);
    t = began_at - 1;
    e = static_cast<size_t>(arc_beat_[a]);
    pos = arcs[a].from - entries[e].state;
  }
  beats.assign(rev.rbegin(), rev.rend());
  back_.clear();
  back_.shrink_to_fit();
  return beats;
}

std::vector<DecodedBeat> bar_pointer_decode(const BarPointerSpace& sp, const RhythmModel& model, const std::vector<FluxFrame>& frames,
                                            const std::vector<Chroma>* chroma) {
  BarPointerViterbi v(sp, model);
  v.reserve(frames.size());
  const bool with = chroma != nullptr && chroma->size() == frames.size();
  for (size_t i = 0; i < frames.size(); ++i) v.push(frames[i], with ? &(*chroma)[i] : nullptr);
  return v.finish();
}

}  // namespace d2m
