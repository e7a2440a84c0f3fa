#include "beat_selector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tap_source.hpp"

namespace d2m {

void AudioClockMap::callback(std::int64_t frames, std::int64_t raw_us, double rate) {
  if (frames == last_frames_) return;
  last_frames_ = frames;
  const double now_s = static_cast<double>(raw_us) / 1e6;
  recent_[at_] = {now_s, now_s - static_cast<double>(frames) / rate};
  at_ = (at_ + 1) % recent_.size();
  double best = 1e300;
  for (const auto& [when, off] : recent_)
    if (now_s - when <= 0.2 && now_s >= when) best = std::min(best, off);
  offset_s_ = best;
  valid_ = true;
}

std::string beat_status_text(const BeatStatus& s) {
  char b[160];
  if (s.active != BeatSourceKind::Audio) {
    const char* check = s.audio_agrees == 1 ? "audio agrees" : s.audio_agrees == 0 ? "audio disagrees" : "no audio beat";
    if (s.audio_agrees == 0 && s.audio_bpm > 0)
      std::snprintf(b, sizeof b, "%s %.1f bpm · %s (%.1f bpm)", beat_source_name(s.active), s.bpm, check, s.audio_bpm);
    else
      std::snprintf(b, sizeof b, "%s %.1f bpm · %s", beat_source_name(s.active), s.bpm, check);
  } else if (s.fell_back_from >= 0) {
    const char* from = beat_source_name(static_cast<BeatSourceKind>(s.fell_back_from));
    if (s.bpm > 0) std::snprintf(b, sizeof b, "%s %s → audio %.1f bpm", from, s.fell_back_present ? "stopped" : "gone", s.bpm);
    else std::snprintf(b, sizeof b, "%s %s → audio", from, s.fell_back_present ? "stopped" : "gone");
  } else if (s.bpm > 0) {
    std::snprintf(b, sizeof b, "audio %.1f bpm", s.bpm);
  } else {
    std::snprintf(b, sizeof b, "audio");
  }
  return b;
}

BeatSelector::BeatSelector(const BeatSelectorConfig& c, BeatSource* link, BeatSource* clock, TapSource* tap, BeatControl* control, Emit emit)
    : cfg_(c), tap_(tap), control_(control), emit_(std::move(emit)), mode_(c.mode) {
  src_[static_cast<int>(BeatSourceKind::Link)] = link;
  src_[static_cast<int>(BeatSourceKind::MidiClock)] = clock;
  src_[static_cast<int>(BeatSourceKind::Tap)] = tap;
  mode_out_ = static_cast<int>(mode_);
}

BeatStatus BeatSelector::status() const {
  BeatStatus s;
  s.active = active();
  s.mode = static_cast<BeatSourceKind>(mode_out_.load(std::memory_order_relaxed));
  s.bpm = bpm_.load(std::memory_order_relaxed);
  s.audio_agrees = agrees_.load(std::memory_order_relaxed);
  s.audio_bpm = audio_bpm_.load(std::memory_order_relaxed);
  s.fell_back_from = fell_from_.load(std::memory_order_relaxed);
  s.fell_back_present = fell_present_.load(std::memory_order_relaxed);
  return s;
}

bool BeatSelector::usable(int k, BeatGrid& g, bool auto_mode) {
  BeatSource* s = src_[k];
  if (!s) return false;
  g = s->grid();
  if (!g.present || !g.playing || g.bpm <= 0) {
    refused_[k] = false;
    return false;
  }
  if (!std::isfinite(g.bpm) || g.bpm < cfg_.min_bpm || g.bpm > cfg_.max_bpm) {
    if (!refused_[k] && cfg_.verbose)
      std::fprintf(stderr, "d2m live: ignored the %s at %.1f bpm (beat sources are taken at %.0f-%.0f bpm); the beat stays with %s\n",
                   k == static_cast<int>(BeatSourceKind::Link) ? "Link session" : beat_source_name(static_cast<BeatSourceKind>(k)), g.bpm,
                   cfg_.min_bpm, cfg_.max_bpm, beat_source_name(active()));
    refused_[k] = true;
    // The source in use carries on from its last good grid; another one is not taken.
    if (static_cast<int>(active()) == k && good_[k].bpm > 0) return g = good_[k], true;
    return false;
  }
  refused_[k] = false;
  if (auto_mode && !g.transport) return false;  // auto follows a session only once it says it plays
  good_[k] = g;
  return true;
}

void BeatSelector::choose(double now) {
  if (control_) {
    const int want = control_->take_select();
    if (want >= 0) {
      mode_ = static_cast<BeatSourceKind>(want);
      mode_out_ = want;
      if (mode_ != BeatSourceKind::Tap && tap_) tap_->clear();
      if (cfg_.verbose) std::fprintf(stderr, "d2m live: beat source %s chosen\n", beat_source_name(mode_));
    }
  }
  int next = static_cast<int>(BeatSourceKind::Audio);
  BeatGrid g;
  if (mode_ == BeatSourceKind::Auto) {
    for (BeatSourceKind k : {BeatSourceKind::Link, BeatSourceKind::MidiClock, BeatSourceKind::Tap})
      if (usable(static_cast<int>(k), g, k == BeatSourceKind::Link)) {
        next = static_cast<int>(k);
        break;
      }
  } else if (mode_ != BeatSourceKind::Audio) {
    if (usable(static_cast<int>(mode_), g, false)) next = static_cast<int>(mode_);
  }
  // The other configured sources are read too, so that a refused tempo is said when it comes.
  for (int k = 1; k < kBeatSourceKinds; ++k)
    if (k != next && src_[k]) {
      BeatGrid other;
      usable(k, other, mode_ == BeatSourceKind::Auto && k == static_cast<int>(BeatSourceKind::Link));
    }
  const int was = active_.load(std::memory_order_relaxed);
  if (next == was) return;
  if (next == static_cast<int>(BeatSourceKind::Audio)) {
    const BeatGrid last = src_[was] ? src_[was]->grid() : BeatGrid{};
    // The audio stands in for the source that stopped or went (not for one the user left).
    fell_from_ = mode_ == BeatSourceKind::Audio ? -1 : was, fell_present_ = last.present;
    // The audio's schedule starts from the beat last emitted: the tracker's next beat is taken if it
    // keeps the phase, else it has to hold its new phase first.
    anchor_t_ = last_t_, off_ = 0, holding_ = false;
  } else {
    fell_from_ = -1;
    bpm_ = g.bpm;
  }
  active_ = next;
  MusicEvent e;
  e.kind = MusicEvent::Kind::Source;
  e.time_s = now;
  e.value = static_cast<float>(next);
  e.label = static_cast<char>('0' + was);
  emit_(e);
}

void BeatSelector::emit_beat(double t, double bpm, int bib_raw, int meter, float confidence, std::int64_t frame) {
  meter = std::max(1, meter);
  const int bib = ((bib_raw - 1 + bar_offset_) % meter + meter) % meter + 1;
  if (bib == 1) ++bar_;
  MusicEvent e;
  e.kind = MusicEvent::Kind::Beat;
  e.frame = frame;
  e.time_s = t;
  e.bpm = bpm;
  e.confidence = confidence;
  e.beat_in_bar = static_cast<std::int8_t>(bib);
  e.bar = bar_;
  e.meter = static_cast<std::int8_t>(meter);
  last_t_ = t, period_ = 60.0 / bpm, last_bib_ = bib_raw, meter_ = meter;
  bpm_ = bpm;
  emit_(e);
  if (bib == 1) {
    e.kind = MusicEvent::Kind::Downbeat;
    emit_(e);
  }
}

void BeatSelector::emit_external(const BeatGrid& g, double now, const AudioClockMap& map, double holdover, std::int64_t frame, std::int64_t jack_origin) {
  const double period = 60.0 / g.bpm;
  // On JACK's frame clock when both the grid and the audio input keep it: exact, however the wall clock goes.
  const double t_ref = g.has_frame && jack_origin != 0
                           ? static_cast<std::int32_t>(g.ref_frame - static_cast<std::uint32_t>(jack_origin)) / g.frame_rate + holdover
                           : map.audio_s(g.ref_us) + holdover;
  ext_t_ref_ = t_ref, ext_beat_ = g.beat, ext_bpm_ = g.bpm, have_ext_ = true;
  bpm_ = g.bpm;
  // The first beat of the grid that keeps half a period (of either tempo) after the last one emitted,
  // and is not long past (a Start's downbeat is known only with its first clock).
  const double earliest = std::max(last_t_ + 0.5 * std::max(period, period_), now - 0.08);
  const double n = std::ceil(g.beat + (earliest - nudge_s_ - t_ref) / period - 1e-9);
  const double t = t_ref + (n - g.beat) * period + nudge_s_;
  if (t > now + cfg_.lead_s) return;
  const int meter = std::max(1, g.meter);
  const auto in_bar = static_cast<int>(std::fmod(std::fmod(n, meter) + meter, meter));
  emit_beat(t, g.bpm, in_bar + 1, meter, 1.0f, frame);
}

void BeatSelector::on_audio_beat(const MusicEvent& e, double now) {
  last_now_ = now;
  if (e.bpm <= 0) return;
  const double tb = e.time_s + nudge_s_, p = 60.0 / e.bpm;
  audio_bpm_ = e.bpm;
  last_audio_t_ = tb;
  if (active() != BeatSourceKind::Audio) {
    // The check: does the tracker's beat fall on the grid followed, at its tempo?
    if (have_ext_) {
      const double pe = 60.0 / ext_bpm_;
      const double pos = ext_beat_ + (tb - nudge_s_ - ext_t_ref_) / pe;
      const double off = std::abs(pos - std::round(pos)) * pe;
      const bool agree = std::abs(e.bpm / ext_bpm_ - 1.0) < 0.04 && off < 0.2 * pe;
      agree_score_ += 0.25 * ((agree ? 1.0 : 0.0) - agree_score_);
      agrees_ = agree_score_ >= 0.5 ? 1 : 0;
    }
    return;
  }
  agrees_ = -1;
  bpm_ = e.bpm;
  // No schedule to keep: nothing emitted yet, or not for a while (a pause, a new song).
  const bool first = last_t_ < -1e200 || anchor_t_ < -1e200 || tb - last_t_ > std::max(2.0, 4.0 * period_);
  const double phase = first ? 0.0 : (tb - anchor_t_) / period_;
  const double frac = phase - std::round(phase);
  const bool on_schedule = std::abs(frac) <= 0.25;
  const bool spaced = first || tb - last_t_ >= 0.5 * std::max(p, period_);
  if (first || on_schedule) {
    off_ = 0, holding_ = false;
    anchor_t_ = tb;
    if (spaced) emit_beat(tb, e.bpm, e.beat_in_bar, e.meter, e.confidence, e.frame);
    else period_ = p;  // the schedule carried on to this beat already: it re-anchors the grid, no second beat
    return;
  }
  // Off the schedule: sustained evidence moves it, a few beats do not. The schedule then takes the
  // tracker's phase; this beat is emitted only if it keeps half a period from the last one (else the
  // next, a period on, is the first of the new phase).
  if (++off_ >= cfg_.phase_change_beats) {
    off_ = 0, holding_ = false;
    anchor_t_ = tb;
    period_ = p;
    if (cfg_.verbose) std::fprintf(stderr, "d2m live: the audio beat's phase moved by %.2f of a beat; following it\n", frac);
    if (spaced) emit_beat(tb, e.bpm, e.beat_in_bar, e.meter, e.confidence, e.frame);
    return;
  }
  holding_ = true;
}

void BeatSelector::update(double now, const AudioClockMap& map, double holdover, std::int64_t frame, std::int64_t jack_origin) {
  last_now_ = now;
  if (control_) {
    if (const std::int64_t n = control_->take_nudge_us()) nudge_s_ += static_cast<double>(n) / 1e6;
    if (const std::int64_t at = control_->take_downbeat_us(); at != 0 && map.valid() && last_t_ > -1e200) {
      // The emitted beat nearest the press (the last one, or the one due next) becomes the bar's first.
      const double x = map.audio_s(at) + holdover;
      const int cand = std::abs(x - last_t_) <= std::abs(last_t_ + period_ - x) ? last_bib_ : last_bib_ + 1;
      const int m = std::max(1, meter_);
      const int out = ((cand - 1 + bar_offset_) % m + m) % m + 1;
      bar_offset_ = ((bar_offset_ + 1 - out) % m + m) % m;
      if (cfg_.verbose) std::fprintf(stderr, "d2m live: downbeat set by the user\n");
    }
  }
  choose(now);
  const int k = active_.load(std::memory_order_relaxed);
  if (k != static_cast<int>(BeatSourceKind::Audio)) {
    if (!map.valid()) return;
    BeatGrid g = src_[k]->grid();
    if (refused_[k] || g.bpm <= 0) g = good_[k];
    if (g.bpm > 0) emit_external(g, now, map, holdover, frame, jack_origin);
    return;
  }
  have_ext_ = false;
  if (now - last_audio_t_ > 3.0) agrees_ = -1;
  // The audio schedule held against off-phase tracker beats carries on on its own, while the tracker
  // still reports beats (it stops with the music, and then so does the schedule).
  if (holding_ && now - last_audio_t_ < 2.0 * period_ + 0.2) {
    const double next = anchor_t_ + std::ceil((std::max(last_t_ + 0.5 * period_, now - 0.03) - anchor_t_) / period_ - 1e-9) * period_;
    if (next <= now + cfg_.lead_s) {
      const int m = std::max(1, meter_);
      const int beats = static_cast<int>(std::lround((next - last_t_) / period_));
      emit_beat(next, 60.0 / period_, (last_bib_ - 1 + beats) % m + 1, m, 0.5f, frame);
    }
  } else if (holding_) {
    holding_ = false;
  }
}

}  // namespace d2m
