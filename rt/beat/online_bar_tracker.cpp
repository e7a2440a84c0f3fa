#include "online_bar_tracker.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "beat_activation_model.hpp"
#include "rt/core/error.hpp"
#include "rt/dsp/onset.hpp"

namespace d2m {

namespace {
BandFluxConfig flux_config(const OnlineBarConfig& c) {
  BandFluxConfig f;
  f.sample_rate = c.sample_rate;
  f.hop = c.hop;
  return f;
}
BarPointerConfig space_config(const OnlineBarConfig& c) {
  BarPointerConfig s = c.space;
  s.frame_rate = c.sample_rate / c.hop;
  if (c.network) s.observation_weight = c.network_weight;
  return s;
}
}  // namespace

OnlineBarTracker::OnlineBarTracker(const OnlineBarConfig& config, const RhythmModel& model)
    : cfg_(config), model_(config.network ? builtin_activation_structure() : model), flux_(flux_config(cfg_)), space_(space_config(cfg_), model_),
      filter_(space_, model_, cfg_.reset_probability),
      cq_(onset_cq_config(cfg_.sample_rate / 2, cfg_.hop / 2)), half_hop_(static_cast<size_t>(cfg_.hop / 2)),
      mags_(static_cast<size_t>(cq_.bins())) {
  period_mass_.assign(static_cast<size_t>(space_.max_period() + 1), 0.0);
  meter_mass_.assign(model_.meters().size(), 0.0);
  for (const auto& m : model_.meters()) max_beats_ = std::max(max_beats_, m.beats);
  if (cfg_.network) {
    if (!cfg_.network->causal()) throw InputError("the live tracker needs a causal beat network");
    if (cfg_.network->bands() != flux_.bands())
      throw InputError("the beat network reads " + std::to_string(cfg_.network->bands()) + " bands and the tracker makes " + std::to_string(flux_.bands()));
    network_.emplace(*cfg_.network);
    network_ll_.assign(static_cast<size_t>(model_.classes()), 0.0f);
  }
  // A beat is predicted at least the features' latency after the frame: ahead of the frame's own newest
  // sample. The frame is decided a hop later (process()), so such a beat may have passed by up to a hop;
  // it is then committed at once (never in the past), not pushed on to the beat after.
  lead_ = (flux_.latency_samples() + cfg_.hop - 1) / cfg_.hop;
  pending_.assign(static_cast<size_t>(cfg_.hop), 0.0f);
  hist_.assign(static_cast<size_t>(space_.max_period() + lead_ + 1), 0.0);
  bib_hist_.assign(hist_.size() * static_cast<size_t>(max_beats_), 0.0);
}

void OnlineBarTracker::reset() {
  stage_ = kIdle;
  flux_.reset();
  if (network_) network_->reset();
  filter_.reset();
  heard_ = false;
  period_ = meter_ = rival_period_ = rival_meter_ = 0;
  rival_s_ = rival_meter_s_ = 0;
  bpm_ = 0;
  last_beat_s_ = -1e9, next_beat_s_ = -1, disagree_s_ = 0;
  bar_ = 0;
  started_s_ = static_cast<double>(samples_) / cfg_.sample_rate;
}

double OnlineBarTracker::frame_time(std::int64_t f) const {
  return (static_cast<double>(f + 1) * cfg_.hop - flux_.latency_samples()) / cfg_.sample_rate;
}

int OnlineBarTracker::update_hypothesis(double hop_s) {
  // Posterior per period (meters summed), and the strongest tempo hypothesis.
  std::fill(period_mass_.begin(), period_mass_.end(), 0.0);
  const auto& blocks = space_.blocks();
  const auto& mass = filter_.block_mass();
  for (size_t b = 0; b < blocks.size(); ++b) period_mass_[static_cast<size_t>(blocks[b].period)] += mass[b];
  auto group = [&](int centre) {
    double s = 0;
    const int lo = std::max(space_.min_period(), static_cast<int>(std::floor(centre * (1 - cfg_.tempo_group))));
    const int hi = std::min(space_.max_period(), static_cast<int>(std::ceil(centre * (1 + cfg_.tempo_group))));
    for (int p = lo; p <= hi; ++p) s += period_mass_[static_cast<size_t>(p)];
    return s;
  };
  int best = space_.min_period();
  double best_mass = -1;
  for (int p = space_.min_period(); p <= space_.max_period(); ++p) {
    const double g = period_mass_[static_cast<size_t>(p - 1 > 0 ? p - 1 : p)] + period_mass_[static_cast<size_t>(p)] +
                     (p + 1 <= space_.max_period() ? period_mass_[static_cast<size_t>(p + 1)] : 0.0);
    if (g > best_mass) best_mass = g, best = p;
  }
  int changed = 0;
  auto same = [&](int a, int b) { return std::abs(static_cast<double>(a) / b - 1.0) <= cfg_.tempo_group; };
  // Until the first beat is out the hypothesis follows the posterior freely: nobody dances yet.
  const bool committed = last_beat_s_ > -1e8;
  if (period_ == 0 || !committed) {
    period_ = best;
  } else if (same(best, period_) || (best < 1.25 * period_ && best * 1.25 > period_)) {
    // The same metrical level, or a tempo change within it: followed at once.
    period_ = best;
    rival_s_ = 0;
  } else if (group(best) > group(period_)) {
    rival_s_ = rival_period_ && same(best, rival_period_) ? rival_s_ + hop_s : hop_s;
    rival_period_ = best;
    if (rival_s_ >= cfg_.level_change_s) period_ = best, rival_s_ = 0, changed |= kTempoLevel;
  } else {
    rival_s_ = 0;
  }
  double total = 0;
  for (double m : period_mass_) total += m;
  hypothesis_mass_ = total > 0 ? group(period_) / total : 0.0;
  // The meter within the tempo hypothesis, with the same patience.
  std::fill(meter_mass_.begin(), meter_mass_.end(), 0.0);
  const auto& meters = model_.meters();
  for (size_t b = 0; b < blocks.size(); ++b)
    if (same(blocks[b].period, period_))
      for (size_t m = 0; m < meters.size(); ++m)
        if (meters[m].beats == blocks[b].meter) meter_mass_[m] += mass[b];
  const int top = meters[static_cast<size_t>(std::max_element(meter_mass_.begin(), meter_mass_.end()) - meter_mass_.begin())].beats;
  if (meter_ == 0 || top == meter_ || !committed) {
    meter_ = top;
    rival_meter_s_ = 0;
  } else {
    rival_meter_s_ = rival_meter_ == top ? rival_meter_s_ + hop_s : hop_s;
    rival_meter_ = top;
    if (rival_meter_s_ >= cfg_.meter_change_s) meter_ = top, rival_meter_s_ = 0, changed |= kMeter;
  }
  return changed;
}

namespace {
// A hop's work in stages, in order, with their shares of its time (in units of one slice of the filter's
// step; from a profile of the live callback, BM_LiveCallback): the beat features, the filter's
// observation, the filter's slices, and between them the intensity transform's two halves (the signal
// halved, then the constant-Q transform), apart, so that no period gets two of the larger stages.
enum Stage { kFeatures, kObserve, kSlice, kHalve, kIntensity };
constexpr int kStages = 4 + BarPointerFilter::kSlices;
constexpr int kHalveAt = 2 + BarPointerFilter::kSlices / 4, kIntensityAt = 3 + 3 * BarPointerFilter::kSlices / 4;
constexpr Stage stage_kind(int i) {
  return i == 0 ? kFeatures : i == 1 ? kObserve : i == kHalveAt ? kHalve : i == kIntensityAt ? kIntensity : kSlice;
}
constexpr double stage_cost(int i) {
  switch (stage_kind(i)) {
    case kFeatures: return 2.0;
    case kObserve: return 1.8;
    case kHalve: return 1.0;
    case kIntensity: return 2.0;
    default: return 1.0;
  }
}
// Where each stage starts in that measure, and (at kStages) the whole hop's.
constexpr std::array<double, kStages + 1> kStart = [] {
  std::array<double, kStages + 1> a{};
  for (int i = 0; i < kStages; ++i) a[static_cast<size_t>(i) + 1] = a[static_cast<size_t>(i)] + stage_cost(i);
  return a;
}();
}  // namespace

void OnlineBarTracker::work(double fraction) {
  // Each stage is run once the share of the hop that has arrived reaches where it starts.
  while (stage_ >= 0 && kStart[static_cast<size_t>(stage_)] < fraction * kStart[kStages]) run_stage();
}

void OnlineBarTracker::run_stage() {
  switch (stage_kind(stage_)) {
    case kFeatures:
      frame_features_ = flux_.process(pending_.data());
      ++frame_;
      break;
    case kObserve:
      // The network hears every frame (its memory of the past is its input's).
      if (network_) network_->process(flux_.band_magnitudes(), activation_);
      // Until the first onset (digital silence from the start) there is nothing to filter.
      if (!heard_ && frame_features_[0] <= 0 && frame_features_[1] <= 0) {
        filtering_ = false;
        break;
      }
      heard_ = filtering_ = true;
      if (network_) {
        activation_log_likelihoods(activation_, model_.cells(), network_ll_.data());
        filter_.begin_scored(network_ll_.data());
      } else {
        filter_.begin(frame_features_, &flux_.chroma());
      }
      break;
    case kSlice:
      if (filtering_) filter_.advance();
      break;
    case kHalve:
      half_.process(pending_.data(), static_cast<size_t>(cfg_.hop), half_hop_.data());
      break;
    case kIntensity:
      cq_.process(half_hop_.data(), mags_.data());
      break;
  }
  if (++stage_ == kStages) stage_ = filtering_ ? kFiltered : kIdle;
}

bool OnlineBarTracker::process(const float* hop, MusicEvent* beat, MusicEvent* level, bool* changed) {
  if (changed) *changed = false;
  samples_ += cfg_.hop;
  // The hop before this one: whatever work() left of it is done now, and then it is decided, with this
  // hop's end as the present. This hop waits for work() or the next call.
  while (stage_ >= 0) run_stage();
  const bool decide = stage_ == kFiltered;
  filtering_ = false;
  std::copy(hop, hop + cfg_.hop, pending_.begin());
  stage_ = 0;
  if (!decide) return false;
  const double hop_s = cfg_.hop / cfg_.sample_rate;
  if (const int what = update_hypothesis(hop_s)) {
    if (what & kTempoLevel) ++level_changes_;
    if (what & kMeter) ++meter_changes_;
    if (level && changed) {
      *level = MusicEvent{};
      level->kind = MusicEvent::Kind::Tempo;
      level->frame = samples_;
      level->time_s = static_cast<double>(samples_) / cfg_.sample_rate;
      level->bpm = space_.bpm_of_period(period_);
      level->meter = static_cast<std::int8_t>(meter_);
      level->level_change = true;
      *changed = true;
    }
  }
  // Frames to the next beat, for every state of the hypothesis: its position advances one a frame, and
  // its next beat begins where the position reaches a multiple of its period (at least lead_ frames on:
  // see the constructor).
  std::fill(hist_.begin(), hist_.end(), 0.0);
  std::fill(bib_hist_.begin(), bib_hist_.end(), 0.0);
  const auto& post = filter_.posterior();
  double wp = 0, w = 0;
  for (const auto& b : space_.blocks()) {
    if (b.meter != meter_ || std::abs(static_cast<double>(b.period) / period_ - 1.0) > cfg_.tempo_group) continue;
    // State j = k * period + pos: its next beat is beat k where pos is 0, else beat k + 1, pos frames on.
    const float* p = post.data() + b.offset;
    for (int k = 0; k < b.meter; ++k)
      for (int pos = 0; pos < b.period; ++pos) {
        const double a = *p++;
        int dd = pos == 0 ? 0 : b.period - pos, next_beat = pos == 0 ? k : k + 1;
        if (dd < lead_) dd += b.period, ++next_beat;
        while (next_beat >= b.meter) next_beat -= b.meter;
        hist_[static_cast<size_t>(dd)] += a;
        bib_hist_[static_cast<size_t>(dd * max_beats_ + next_beat)] += a;
        wp += a * b.period, w += a;
      }
  }
  if (w <= 0) return false;
  const double period = wp / w;
  bpm_ = 60.0 * cfg_.sample_rate / cfg_.hop / period;
  int mode = lead_;
  double mode_mass = -1;
  for (size_t d = static_cast<size_t>(lead_); d < hist_.size(); ++d)
    if (hist_[d] > mode_mass) mode_mass = hist_[d], mode = static_cast<int>(d);
  const double* bh = &bib_hist_[static_cast<size_t>(mode * max_beats_)];
  const int bib = static_cast<int>(std::max_element(bh, bh + max_beats_) - bh);
  // Sub-frame: the posterior's mean over a quarter period either side of the mode.
  double sm = 0, sd = 0;
  const int half = std::max(1, static_cast<int>(period / 4));
  for (int d = std::max(lead_, mode - half); d <= std::min(static_cast<int>(hist_.size()) - 1, mode + half); ++d)
    sm += hist_[static_cast<size_t>(d)], sd += hist_[static_cast<size_t>(d)] * d;
  const double period_s = period * hop_s;
  const double predicted = frame_time(frame_) + (sm > 0 ? sd / sm : mode) * hop_s + (cfg_.network ? cfg_.network->offset_s() : model_.offset_s());
  const double now = static_cast<double>(samples_) / cfg_.sample_rate;
  // Not sure enough of a tempo for a first beat: no schedule yet (the first one starts from the
  // prediction of the hop that is sure).
  if (last_beat_s_ < -1e8 && hypothesis_mass_ < cfg_.first_beat_mass && now - started_s_ < cfg_.meter_change_s) {
    next_beat_s_ = -1;
    return false;
  }
  // A schedule: the next beat follows the prediction while the two agree within a quarter period, so
  // that a prediction already moving on to the beat after (as the posterior's peak passes) does not
  // skip the one due; when they disagree for a whole period, the prediction's phase is taken.
  if (next_beat_s_ < 0) {
    next_beat_s_ = predicted;
  } else {
    const double k = std::round((predicted - next_beat_s_) / period_s);
    const double near = predicted - k * period_s;
    if (std::abs(near - next_beat_s_) <= 0.25 * period_s) {
      next_beat_s_ = std::max(near, now);
      disagree_s_ = 0;
    } else if ((disagree_s_ += hop_s) >= cfg_.rephase_periods * period_s) {
      next_beat_s_ = predicted;
      while (next_beat_s_ - last_beat_s_ < 0.5 * period_s) next_beat_s_ += period_s;
      disagree_s_ = 0;
    }
  }
  if (next_beat_s_ > now + hop_s) return false;
  const double t = std::max(next_beat_s_, now);
  // Its place in the bar: the prediction's, counted back to this beat.
  const int back = static_cast<int>(std::lround((predicted - t) / period_s));
  const int in_bar = ((bib - back) % meter_ + meter_) % meter_;
  if (in_bar == 0) ++bar_;
  last_beat_s_ = t;
  next_beat_s_ = t + period_s;
  lead_sum_s_ += t - now;
  ++committed_;
  if (beat) {
    *beat = MusicEvent{};
    beat->kind = MusicEvent::Kind::Beat;
    beat->frame = samples_;
    beat->time_s = t;
    beat->bpm = bpm_;
    beat->confidence = static_cast<float>(std::clamp(mode_mass / w, 0.0, 1.0));
    beat->beat_in_bar = static_cast<std::int8_t>(in_bar + 1);
    beat->bar = bar_;
    beat->meter = static_cast<std::int8_t>(meter_);
  }
  return true;
}

}  // namespace d2m
