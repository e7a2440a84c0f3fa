#include "live_engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "rt/core/raw_clock.hpp"

namespace d2m {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

LiveAnalyzerConfig analyzer_config(const LiveEngineConfig& c) {
  LiveAnalyzerConfig a;
  a.input_rate = c.input_rate;
  a.max_period = c.max_period;
  a.tracker.space.min_bpm = c.min_bpm;
  a.tracker.space.max_bpm = c.max_bpm;
  return a;
}

std::string fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

LiveEngine::LiveEngine(const MotionDatabase& db, const LiveEngineConfig& c)
    : db_(db), cfg_(c), analyzer_(analyzer_config(c), queue_), planner_(db, c.planner), feet_(db),
      selector_(c.beat, c.link_source, c.clock_source, c.tap_source, c.beat_control, [this](const MusicEvent& e) { on_beat_event(e); }) {
  const size_t nj = db.skeleton.joints.size();
  bus_ = std::make_unique<PoseBus>(nj);
  pose_.resize(nj);
  packed_.assign(nj * 7, 0.0f);
  shown_.reserve(16);
  if (!c.events_path.empty()) log_ = std::make_unique<EventLog>(c.events_path);
  if (!c.record_path.empty()) recorder_ = std::make_unique<BvhRecorder>(c.record_path, db.skeleton, 1.0 / c.pose_hz);
}

LiveEngine::~LiveEngine() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void LiveEngine::audio(const float* const* ch, int nch, int frames, std::int64_t capture_us) {
  if (ch) analyzer_.process(ch, nch, frames);
  else analyzer_.gap(frames);  // frames the source missed: time that passed (AudioCallback)
  frames_.store(analyzer_.frames_seen(), std::memory_order_release);
  if (capture_us == 0) capture_us = raw_clock_us();
  const std::uint32_t s = cb_seq_.load(std::memory_order_relaxed);
  cb_seq_.store(s + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  cb_frames_.store(analyzer_.frames_seen(), std::memory_order_relaxed);
  cb_us_.store(capture_us, std::memory_order_relaxed);
  cb_seq_.store(s + 2, std::memory_order_release);
}

bool LiveEngine::last_callback(std::int64_t& frames, std::int64_t& raw_us) const {
  for (;;) {
    const std::uint32_t a = cb_seq_.load(std::memory_order_acquire);
    if (a & 1u) continue;
    frames = cb_frames_.load(std::memory_order_relaxed);
    raw_us = cb_us_.load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (cb_seq_.load(std::memory_order_relaxed) == a) return a != 0;
  }
}

void LiveEngine::start() {
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void LiveEngine::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
  if (log_) log_->finish();
  if (recorder_) recorder_->finish();
}

void LiveEngine::wait_caught_up() const {
  const std::int64_t f = frames_.load(std::memory_order_acquire);
  while (running_.load(std::memory_order_relaxed) && handled_frames_.load(std::memory_order_acquire) < f) std::this_thread::yield();
}

double LiveEngine::audio_time() const { return frames_.load(std::memory_order_relaxed) / cfg_.input_rate; }

LiveStats LiveEngine::stats() const {
  LiveStats s;
  s.beats = beats_, s.keyframes = keyframes_, s.locked_keyframes = locked_keyframes_, s.poses = poses_;
  s.dropped_events = queue_.dropped(), s.replans = replans_, s.min_planned_ahead_s = min_ahead_, s.bpm = bpm_;
  s.holdover = in_holdover_, s.holdovers = holdovers_, s.planned_ahead_s = ahead_;
  s.planner_mean_us = plan_n_ ? plan_sum_us_ / static_cast<double>(plan_n_) : 0.0, s.planner_max_us = plan_max_us_;
  s.dropped_writes = (log_ ? log_->dropped() : 0) + (recorder_ ? recorder_->dropped() : 0);
  s.input_dbfs = analyzer_.level_dbfs();
  s.input_quiet = s.input_dbfs <= analyzer_.silence_dbfs();
  return s;
}

// A beat, downbeat or change of source as the selector emits it (engine seconds): to the planner, the
// log and the listener, whatever source it came from.
void LiveEngine::on_beat_event(const MusicEvent& e) {
  const double rate = cfg_.input_rate;
  const std::int64_t origin = frame_origin_.load(std::memory_order_relaxed);
  const double emitted = e.frame / rate + holdover_s_;
  const char* source = beat_source_name(selector_.active());
  switch (e.kind) {
    case MusicEvent::Kind::Beat:
      planner_.on_beat(e.time_s, e.bpm, e.confidence);
      upcoming_beats_.push_back(e.time_s);
      ++beats_;
      bpm_ = e.bpm;
      if (log_)
        log_->line("{\"type\":\"beat\",\"t\":" + fmt("%.4f", e.time_s) + ",\"emitted_t\":" + fmt("%.4f", emitted) +
                   ",\"bpm\":" + fmt("%.2f", e.bpm) + ",\"confidence\":" + fmt("%.3f", e.confidence) +
                   ",\"beat_in_bar\":" + std::to_string(e.beat_in_bar) + ",\"bar\":" + std::to_string(e.bar) +
                   ",\"meter\":" + std::to_string(e.meter) + ",\"frame\":" +
                   std::to_string(origin + static_cast<std::int64_t>(std::llround((e.time_s - holdover_s_) * rate))) +
                   ",\"emitted_frame\":" + std::to_string(origin + e.frame) + ",\"source\":\"" + source + "\"" +
                   (clock_map_.valid() ? ",\"clock_us\":" + std::to_string(clock_map_.raw_us(e.time_s - holdover_s_)) : std::string()) + "}");
      break;
    case MusicEvent::Kind::Downbeat:
      if (log_)
        log_->line("{\"type\":\"downbeat\",\"t\":" + fmt("%.4f", e.time_s) + ",\"bar\":" + std::to_string(e.bar) + ",\"meter\":" +
                   std::to_string(e.meter) + "}");
      break;
    case MusicEvent::Kind::Source: {
      const std::string status = beat_status_text(selector_.status());
      if (cfg_.verbose) std::fprintf(stderr, "d2m live: beat source: %s\n", status.c_str());
      if (log_)
        log_->line("{\"type\":\"source\",\"t\":" + fmt("%.4f", e.time_s) + ",\"source\":\"" + source + "\",\"was\":\"" +
                   beat_source_name(static_cast<BeatSourceKind>(e.label - '0')) + "\",\"status\":" + json_string(status) + "}");
      break;
    }
    default: break;
  }
  if (listener_) listener_(e);
}

void LiveEngine::handle_events(double holdover, double now) {
  MusicEvent e;
  while (queue_.pop(e)) {
    const double t = e.time_s + holdover;
    switch (e.kind) {
      case MusicEvent::Kind::Beat: {
        // The tracker's beat goes to the selector: emitted if the audio is the source, else a check.
        MusicEvent b = e;
        b.time_s = t;
        selector_.on_audio_beat(b, now);
        continue;
      }
      case MusicEvent::Kind::Downbeat:
      case MusicEvent::Kind::Source:
        continue;  // the selector emits the downbeats of the beats it emits
      case MusicEvent::Kind::Intensity:
        planner_.on_intensity(t, e.value);
        if (log_)
          log_->line("{\"type\":\"intensity\",\"t\":" + fmt("%.4f", t) + ",\"db\":" + fmt("%.2f", e.value) + ",\"input_dbfs\":" +
                     fmt("%.1f", e.input_dbfs) + ",\"input_quiet\":" + (e.input_quiet ? "true" : "false") + "}");
        if (sections_.push(t, e.value)) {
          MusicEvent seg;
          seg.kind = MusicEvent::Kind::Segment;
          seg.frame = e.frame;
          seg.time_s = t;
          seg.label = sections_.label();
          if (log_) log_->line("{\"type\":\"segment\",\"t\":" + fmt("%.4f", t) + ",\"label\":\"" + std::string(1, seg.label) + "\"}");
          if (listener_) listener_(seg);
        }
        break;
      case MusicEvent::Kind::Tempo:
        if (log_)
          log_->line("{\"type\":\"tempo\",\"t\":" + fmt("%.4f", t) + ",\"bpm\":" + fmt("%.2f", e.bpm) + ",\"meter\":" +
                     std::to_string(e.meter) + ",\"level_change\":" + (e.level_change ? "true" : "false") + "}");
        break;
      case MusicEvent::Kind::Segment:
        break;
    }
    if (listener_) {
      MusicEvent out = e;
      out.time_s = t;
      // The tempo said downstream is the one followed; the log above keeps the tracker's.
      if (out.kind == MusicEvent::Kind::Tempo && selector_.active() != BeatSourceKind::Audio) out.bpm = selector_.status().bpm;
      listener_(out);
    }
  }
}

void LiveEngine::publish(double t) {
  shown_.clear();
  planner_.sequencer().sample(t, pose_, &shown_);
  if (cfg_.foot_lock) feet_.apply(t, planner_.sequencer().current_clip(), planner_.sequencer().current_src(), pose_);
  for (const ShownKeyframe& k : shown_) {
    ++keyframes_;
    if (k.beat_locked) ++locked_keyframes_;
    if (log_)
      log_->line("{\"type\":\"keyframe\",\"t\":" + fmt("%.4f", k.t) + ",\"beat_locked\":" + (k.beat_locked ? "true" : "false") +
                 ",\"warp_fallback\":" + (k.warp_fallback ? "true" : "false") + ",\"scale\":" + fmt("%.3f", k.scale) +
                 ",\"clip\":" + json_string(db_.clips[static_cast<size_t>(k.clip)].name) + ",\"frame\":" + std::to_string(k.frame) + "}");
  }
  for (size_t j = 0; j < pose_.rotation.size(); ++j) {
    float* p = packed_.data() + j * 7;
    p[0] = static_cast<float>(pose_.translation[j].x()), p[1] = static_cast<float>(pose_.translation[j].y());
    p[2] = static_cast<float>(pose_.translation[j].z());
    p[3] = static_cast<float>(pose_.rotation[j].w()), p[4] = static_cast<float>(pose_.rotation[j].x());
    p[5] = static_cast<float>(pose_.rotation[j].y()), p[6] = static_cast<float>(pose_.rotation[j].z());
  }
  const double half = 0.5 / cfg_.pose_hz;
  bool beat = false;
  while (!upcoming_beats_.empty() && upcoming_beats_.front() < t + half) {
    beat = beat || upcoming_beats_.front() >= t - half - 0.05;
    upcoming_beats_.erase(upcoming_beats_.begin());
  }
  const bool locked = planner_.locked(t);
  bus_->publish(t, locked ? planner_.bpm() : 0.0, beat, locked, sections_.label(), packed_.data());
  if (recorder_ && (cfg_.record_until_s <= 0 || t < cfg_.record_until_s - 1e-9)) recorder_->add(pose_);
  ++poses_;
  const double ahead = planner_.planned_ahead(t);
  ahead_ = ahead;
  if (ahead < min_ahead_) min_ahead_ = ahead;
}

void LiveEngine::run() {
  const double rate = cfg_.input_rate, tick = 1.0 / cfg_.pose_hz, lat = cfg_.output_latency_s;
  std::int64_t seen = -1;
  auto seen_wall = Clock::now();
  double t = 0;  // engine time: audio time plus any holdover, never decreasing
  bool hold = false;
  // Audio time against the wall clock, smoothed: callbacks arrive with jitter, the pose clock must not.
  double offset = 0;
  bool have_offset = false;
  const auto epoch = Clock::now();
  while (running_.load(std::memory_order_relaxed)) {
    const std::int64_t f = frames_.load(std::memory_order_acquire);
    const auto wall = Clock::now();
    if (f != seen) {
      if (seen < 0 && !cfg_.freewheel) holdover_s_ = t - f / rate;  // the first period: the clock takes over from idle
      if (hold) {
        // Audio is back: the clock follows it again, from where the holdover had taken it.
        hold = false;
        in_holdover_ = false;
        holdover_s_ = t - f / rate;
        if (cfg_.verbose) std::fprintf(stderr, "d2m live: audio is back at %.2f s; following it again\n", t);
        if (log_) log_->line("{\"type\":\"audio_resumed\",\"t\":" + fmt("%.4f", t) + "}");
      }
      seen = f, seen_wall = wall;
      const double measured = f / rate + holdover_s_ - seconds_between(epoch, wall);
      if (!have_offset || std::abs(measured - offset) > 0.05) offset = measured, have_offset = true;
      else offset += 0.02 * (measured - offset);
    }
    const double since = seconds_between(seen_wall, wall);
    if (!cfg_.freewheel && !hold && since > cfg_.stall_s && seen >= 0) {
      hold = true;
      in_holdover_ = true;
      ++holdovers_;
      if (cfg_.verbose) std::fprintf(stderr, "d2m live: no audio for %.2f s; the dancer carries on the last tempo\n", since);
      if (log_) log_->line("{\"type\":\"holdover\",\"t\":" + fmt("%.4f", t) + "}");
    }
    double now = seen / rate + holdover_s_;
    if (!cfg_.freewheel) {
      if (hold) now += since;
      else now = std::min(seconds_between(epoch, wall) + offset, now + 0.05);  // never far ahead of the last callback
    }
    if (seen < 0) now = cfg_.freewheel ? 0.0 : std::max(0.0, since - 0.5);  // idle while waiting for the first period
    t = std::max(t, now);
    handle_events(holdover_s_, t);
    std::int64_t cb_frames = 0, cb_us = 0;
    if (!cfg_.freewheel && last_callback(cb_frames, cb_us)) clock_map_.callback(cb_frames, cb_us, rate);
    selector_.update(t, clock_map_, holdover_s_, f, frame_origin_.load(std::memory_order_relaxed));
    const auto p0 = Clock::now();
    planner_.update(t + lat);
    const double us = seconds_between(p0, Clock::now()) * 1e6;
    plan_sum_us_ = plan_sum_us_ + us, ++plan_n_;
    if (us > plan_max_us_) plan_max_us_ = us;
    replans_ = planner_.replans();
    bool produced = false;
    while (static_cast<double>(next_tick_) * tick <= t + lat) {
      publish(static_cast<double>(next_tick_) * tick);
      ++next_tick_;
      produced = true;
    }
    handled_frames_.store(seen, std::memory_order_release);
    if (cfg_.freewheel) {
      if (!produced) std::this_thread::yield();
    } else {
      // Sleep until the next tick is due, at most 1 ms, so publication follows the audio clock closely.
      const double due = static_cast<double>(next_tick_) * tick - lat - t;
      std::this_thread::sleep_for(std::chrono::duration<double>(std::clamp(due, 0.0002, 0.001)));
    }
  }
}

}  // namespace d2m
