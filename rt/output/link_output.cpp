#include "link_output.hpp"

#include "link_session.hpp"
#include <algorithm>
#include <chrono>
#include <cmath>

#include "rt/core/raw_clock.hpp"
#include "rt/live/live_engine.hpp"

namespace d2m {

LinkOutput::LinkOutput(const LiveEngine& engine, double input_rate, std::shared_ptr<LinkSession> session)
    : session_(session ? std::move(session) : std::make_shared<LinkSession>()), engine_(engine), rate_(input_rate), recent_(1024, {-1e300, 1e300}) {}

LinkOutput::~LinkOutput() { stop(); }

void LinkOutput::start() {
  session_->link.enable(true);
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void LinkOutput::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
  session_->link.enable(false);
}

void LinkOutput::notify(const MusicEvent& e) {
  if (e.kind == MusicEvent::Kind::Beat) events_.push(e);
}

std::size_t LinkOutput::peers() const { return session_->link.numPeers(); }

std::int64_t LinkOutput::host_micros_at(double t) const {
  if (!have_clock_.load()) return 0;
  return static_cast<std::int64_t>(std::llround((t + offset_s_.load()) * 1e6)) + mono_to_link_us_.load();
}

void LinkOutput::run() {
  ableton::Link& link = session_->link;
  std::int64_t last_frames = -1;
  MusicEvent e;
  while (running_.load(std::memory_order_relaxed)) {
    // The callbacks' times are on the engine's clock, which Link's is on Linux: any difference, now.
    const std::int64_t m0 = raw_clock_us(), l = link.clock().micros().count(), m1 = raw_clock_us();
    mono_to_link_us_ = l - (m0 + m1) / 2;
    std::int64_t frames = 0, us = 0;
    if (engine_.last_callback(frames, us) && frames != last_frames) {
      last_frames = frames;
      const double now_s = us / 1e6;
      recent_[recent_at_] = {now_s, now_s - frames / rate_};
      recent_at_ = (recent_at_ + 1) % recent_.size();
      double best = 1e300;
      for (const auto& [when, off] : recent_)
        if (now_s - when <= 0.2) best = std::min(best, off);
      offset_s_ = best;
      have_clock_ = true;
    }
    while (events_.pop(e)) {
      if (!have_clock_.load() || e.bpm <= 0 || session_->following.load()) continue;
      const std::chrono::microseconds at(host_micros_at(e.time_s));
      const double quantum = std::max(1, static_cast<int>(e.meter));
      auto state = link.captureAppSessionState();
      state.setTempo(e.bpm, at);
      // The session's beat nearest this one whose place in the bar is the tracker's, mapped to its time.
      const double here = state.beatAtTime(at, quantum);
      const double want_phase = std::max(0, e.beat_in_bar - 1);
      const double beat = std::round((here - want_phase) / quantum) * quantum + want_phase;
      state.forceBeatAtTime(beat, at, quantum);
      link.commitAppSessionState(state);
      published_.fetch_add(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace d2m
