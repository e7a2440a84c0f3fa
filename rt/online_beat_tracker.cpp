#include "online_beat_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace d2m {

namespace {
// The complex difference peaks about 9 ms after the onset it detects (measured on click tracks; see
// offline/beat_tracker.cpp).
constexpr double kCsdLag = 0.009;

// One step of the running normalisation: x above its running mean, in units of its running spread
// (both leaky, with rate a).
double normalised(double x, double a, double& mean, double& var) {
  mean += a * (x - mean);
  const double o = std::max(0.0, x - mean);
  var += a * (o * o - var);
  return var > 1e-12 ? o / std::sqrt(var) : 0.0;
}
}  // namespace

OnlineBeatTracker::OnlineBeatTracker(const OnlineBeatConfig& c)
    : cfg_(c), csd_(2 * c.hop, c.hop), cq_(onset_cq_config(c.sample_rate / 2, c.hop / 2)),
      low_band_(onset_cq_config(c.sample_rate / 2, c.hop / 2)),
      half_hop_(static_cast<size_t>(c.hop / 2)), mags_(static_cast<size_t>(cq_.bins())) {
  const double fr = c.sample_rate / c.hop;
  ring_ = std::max(64, static_cast<int>(c.window_s * fr));
  onset_.assign(static_cast<size_t>(ring_), 0.0);
  low_.assign(static_cast<size_t>(ring_), 0.0);
  score_.assign(static_cast<size_t>(ring_), 0.0);
  ac_.assign(static_cast<size_t>(ring_), 0.0);
  tempo_every_ = std::max(1, static_cast<int>(c.tempo_every_s * fr));
}

int OnlineBeatTracker::latency_samples() const {
  return csd_.latency_samples() + static_cast<int>(std::lround(kCsdLag * cfg_.sample_rate));
}

double OnlineBeatTracker::bpm() const { return period_ > 0 ? 60.0 * cfg_.sample_rate / cfg_.hop / period_ : 0.0; }

double OnlineBeatTracker::onset_time(std::int64_t f) const {
  // Onset frame f is the complex difference of hop f + 2 (two warm-up hops), whose window is centred at
  // hop * (f + 3) - window / 2 = hop * (f + 2) samples.
  return (static_cast<double>(f) + 2.0) * cfg_.hop / cfg_.sample_rate - kCsdLag;
}

void OnlineBeatTracker::estimate_tempo() {
  // The autocorrelation is spread over kTempoSlices hops (each computes a slice of the lags), so that no
  // single period pays for all of it; the choice of tempo runs when the last slice is in.
  const double fr = cfg_.sample_rate / cfg_.hop;
  if (ac_lag_ < 0) {
    ac_have_ = static_cast<int>(std::min<std::int64_t>(frame_ + 1, ring_));
    ac_lmin_ = std::max(2, static_cast<int>(std::floor(60.0 * fr / cfg_.max_bpm)));
    ac_lmax_ = std::min(ac_have_ / 3, static_cast<int>(std::ceil(60.0 * fr / cfg_.min_bpm)));
    if (ac_lmax_ <= ac_lmin_) return;
    ac_lag_ = ac_lmin_;
  }
  const int have = ac_have_, lmin = ac_lmin_, lmax = ac_lmax_;
  const int last_lag = std::min((cfg_.w3 > 0 ? 3 : 2) * lmax + 1, have - 1);
  const int slice = (last_lag - lmin + kTempoSlices) / kTempoSlices;
  auto at = [&](std::int64_t f) { return onset_[static_cast<size_t>(f % ring_)]; };
  for (int end = std::min(last_lag, ac_lag_ + slice - 1); ac_lag_ <= end; ++ac_lag_) {
    const int l = ac_lag_;
    double s = 0;
    for (std::int64_t f = frame_ - have + 1 + l; f <= frame_; ++f) s += at(f) * at(f - l);
    ac_[static_cast<size_t>(l)] = s / (have - l);
  }
  if (ac_lag_ <= last_lag) return;  // more slices to come
  ac_lag_ = -1;
  const int lmax_full = static_cast<int>(std::ceil(60.0 * fr / cfg_.min_bpm));
  double best = -1e300;
  int arg = -1;
  for (int l = lmin; l <= lmax; ++l) {
    double e = ac_[static_cast<size_t>(l)] + cfg_.w2 * ac_[static_cast<size_t>(2 * l)];
    if (cfg_.w3 > 0 && 3 * l <= last_lag) e += cfg_.w3 * ac_[static_cast<size_t>(3 * l)];
    const double oct = std::log2(60.0 * fr / l / cfg_.prior_bpm) / cfg_.prior_octaves;
    double v = std::log(std::max(1e-9, e)) - 0.5 * oct * oct;
    // Tempo changes, but not on a whim; until the history covers every candidate lag three times, the
    // early guesses (made from the faster lags only) stay free to move.
    if (period_ > 0 && lmax == lmax_full) v -= cfg_.tempo_change_penalty * std::abs(std::log2(l / period_));
    if (v > best) best = v, arg = l;
  }
  if (arg < 0) return;
  // Sub-frame period from a parabola through the autocorrelation around the peak.
  double p = arg;
  if (arg > lmin && arg < lmax) {
    const double a = ac_[static_cast<size_t>(arg - 1)], b = ac_[static_cast<size_t>(arg)], c = ac_[static_cast<size_t>(arg + 1)];
    const double den = a - 2 * b + c;
    if (den < 0) p += std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  }
  period_ = p;
}

double OnlineBeatTracker::evidence_near(double t) const {
  const auto c = static_cast<std::int64_t>(std::lround((t + kCsdLag) * cfg_.sample_rate / cfg_.hop - 2.0));
  double best = 0;
  for (std::int64_t f = std::max<std::int64_t>({0, c - 2, frame_ - ring_ + 1}); f <= std::min(frame_, c + 2); ++f)
    best = std::max(best, onset_[static_cast<size_t>(f % ring_)]);
  return best;
}

double OnlineBeatTracker::low_evidence_near(double t) const {
  // Low push i (the flux from constant-Q frame i-1 to frame i) marks the instant between the two frames'
  // centres: ((i + 0.5) hop - latency) at half the rate, less the decimator's delay.
  const double hop2 = cfg_.hop / 2.0, rate2 = cfg_.sample_rate / 2;
  const double x = ((t + HalfbandDecimator::kDelay / cfg_.sample_rate) * rate2 + cq_.latency_samples()) / hop2 - 0.5;
  const auto c = static_cast<std::int64_t>(std::lround(x));
  double best = 0;
  for (std::int64_t f = std::max<std::int64_t>({0, c - 2, low_push_ - ring_ + 1}); f <= std::min(low_push_, c + 2); ++f)
    best = std::max(best, low_[static_cast<size_t>(f % ring_)]);
  return best;
}

void OnlineBeatTracker::check_phase(double grid_beat, double period_s, double now) {
  if (cfg_.swing_ratio <= 0 && cfg_.low_ratio <= 0) return;
  // The evidence at phases 0, 1/3, 1/2 and 2/3 of the tracker's own grid (its latest beat and period,
  // before any shift) over the last swing_periods periods the history holds. Measured afresh at every
  // hop, so that when the grid itself moves between the beats and the off-beats the shift follows at once.
  const double oldest = onset_time(frame_ - ring_ + 3);
  static constexpr double kPhases[4] = {0.0, 1.0 / 3, 0.5, 2.0 / 3};
  double e[4] = {0, 0, 0, 0}, low_on = 0, low_half = 0;
  int periods = 0;
  for (int k = 1; k <= cfg_.swing_periods; ++k) {
    const double start = grid_beat - k * period_s;
    if (start < oldest) break;
    for (int i = 0; i < 4; ++i) e[i] += evidence_near(start + kPhases[i] * period_s);
    low_on += low_evidence_near(start), low_half += low_evidence_near(start + 0.5 * period_s);
    ++periods;
  }
  if (periods < 4) {
    prev_grid_s_ = grid_beat;
    return;
  }
  const double on = e[0], third = e[1], other = std::max(e[2], e[3]);
  // With hysteresis: on at the ratio, off once a third no longer beats the half and two thirds.
  const bool swung = cfg_.swing_ratio > 0 && (phase_shift_ == 1.0 / 3 ? third > other && third > 0.15 * on
                                                                       : third > cfg_.swing_ratio * other && third > 0.25 * on);
  const bool kick_between = cfg_.low_ratio > 0 && low_half > (phase_shift_ == 0.5 ? 1.0 : cfg_.low_ratio) * low_on;
  const double shift = swung ? 1.0 / 3 : kick_between ? 0.5 : 0.0;
  // The grid's own beat moves between the beats and the off-beats from hop to hop (the DP's best frame
  // of the last period): a change of shift that comes with such a move keeps the predicted beat where it
  // was, and the schedule stays. A change with the grid in place is a correction: the schedule moves.
  double moved = std::fmod(grid_beat - prev_grid_s_, period_s);
  if (moved < 0) moved += period_s;
  const bool grid_moved = prev_grid_s_ > -1e8 && std::min(moved, period_s - moved) > 0.15 * period_s;
  prev_grid_s_ = grid_beat;
  if (shift == phase_shift_) return;
  phase_shift_ = shift;
  if (grid_moved || next_beat_s_ < 0) return;
  double next = grid_beat + shift * period_s;
  while (next - next_beat_s_ > 0.5 * period_s) next -= period_s;
  while (next_beat_s_ - next > 0.5 * period_s) next += period_s;
  next_beat_s_ = std::max({next, last_emitted_s_ + 0.5 * period_s, now});
  disagree_ = 0;
}

bool OnlineBeatTracker::process(const float* hop, MusicEvent* beat) {
  samples_ += cfg_.hop;
  const float d = csd_.process(hop);
  half_.process(hop, static_cast<size_t>(cfg_.hop), half_hop_.data());
  cq_.process(half_hop_.data(), mags_.data());
  // The low band's onsets, normalised like the complex difference below.
  const double rate = 1.0 / (cfg_.mean_memory_s * cfg_.sample_rate / cfg_.hop);
  ++low_push_;
  low_[static_cast<size_t>(low_push_ % ring_)] = normalised(low_band_.push(mags_.data()), rate, low_mean_, low_var_);
  if (samples_ < 3 * static_cast<std::int64_t>(cfg_.hop)) return false;
  ++frame_;
  const double on = normalised(d, rate, mean_, var_);
  const auto slot = static_cast<size_t>(frame_ % ring_);
  onset_[slot] = on;
  // Forward DP: the best chain of beats ending here.
  double sc = on;
  if (period_ > 0) {
    double best = 0;
    const auto lo = std::max<std::int64_t>(frame_ - ring_ + 1, frame_ - static_cast<std::int64_t>(std::round(2 * period_)));
    const auto hi = frame_ - static_cast<std::int64_t>(std::round(period_ / 2));
    for (std::int64_t t = lo; t <= hi; ++t) {
      if (t < 0) continue;
      const double lr = std::log((frame_ - t) / period_);
      best = std::max(best, score_[static_cast<size_t>(t % ring_)] - cfg_.tightness * lr * lr);
    }
    sc += best;
  }
  score_[slot] = sc;
  if (++since_tempo_ >= tempo_every_ || ac_lag_ >= 0) {
    if (ac_lag_ < 0) since_tempo_ = 0;
    estimate_tempo();
  }
  if (period_ <= 0 || frame_ < static_cast<std::int64_t>(2 * period_)) return false;
  // The latest beat is the best-scoring frame of the last period; the beat it predicts is a whole number
  // of periods later.
  std::int64_t last = frame_;
  for (std::int64_t t = frame_ - static_cast<std::int64_t>(std::round(period_)) + 1; t <= frame_; ++t)
    if (score_[static_cast<size_t>(t % ring_)] > score_[static_cast<size_t>(last % ring_)]) last = t;
  // No onset at all in the chain (digital silence from the start): there is no beat to predict.
  if (score_[static_cast<size_t>(last % ring_)] <= 0) return false;
  const double period_s = period_ * cfg_.hop / cfg_.sample_rate;
  const double now = static_cast<double>(samples_) / cfg_.sample_rate;
  const double hop_s = cfg_.hop / cfg_.sample_rate;
  check_phase(onset_time(last), period_s, now);
  double predicted = onset_time(last) + (1.0 + phase_shift_) * period_s;
  while (predicted < now - 0.5 * hop_s) predicted += period_s;
  // A schedule, one beat per period: the next beat is a period after the last one committed, moved
  // toward the prediction when that is within a quarter period (phase follows the music smoothly and no
  // beat is skipped); a prediction that disagrees by more for 4 beats running re-phases the schedule.
  if (next_beat_s_ < 0) {
    next_beat_s_ = predicted;
  } else if (now < next_beat_s_ - hop_s) {
    double cand = predicted;
    while (cand - next_beat_s_ > 0.5 * period_s) cand -= period_s;
    while (next_beat_s_ - cand > 0.5 * period_s) cand += period_s;
    if (std::abs(cand - next_beat_s_) <= 0.25 * period_s) next_beat_s_ = std::max(cand, now);
  }
  if (next_beat_s_ <= now + hop_s) {
    const double t = std::max(next_beat_s_, now);
    if (beat) {
      beat->kind = MusicEvent::Kind::Beat;
      beat->frame = samples_;
      beat->time_s = t;
      beat->bpm = bpm();
      double mean = 0;
      for (double v : score_) mean += v;
      mean /= ring_;
      beat->confidence = static_cast<float>(std::clamp(score_[static_cast<size_t>(last % ring_)] / (4 * mean + 1e-9), 0.0, 1.0));
    }
    // Did the prediction agree with the schedule? If not for 4 beats running, take the prediction's phase.
    double off = std::fmod(predicted - t, period_s);
    if (off < 0) off += period_s;
    disagree_ = std::min(off, period_s - off) > 0.25 * period_s ? disagree_ + 1 : 0;
    last_emitted_s_ = t;
    next_beat_s_ = t + period_s;
    if (disagree_ >= 4) {
      while (predicted < next_beat_s_ - 0.5 * period_s) predicted += period_s;
      next_beat_s_ = predicted, disagree_ = 0;
    }
    return true;
  }
  return false;
}

}  // namespace d2m
