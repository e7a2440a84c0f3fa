#include "link_source.hpp"

#include <chrono>

#include "rt/core/raw_clock.hpp"
#include "rt/output/link_session.hpp"

namespace d2m {

std::shared_ptr<LinkSession> make_link_session() { return std::make_shared<LinkSession>(); }

LinkSource::LinkSource(std::shared_ptr<LinkSession> session, int quantum) : session_(std::move(session)), quantum_(quantum < 1 ? 4 : quantum) {}

LinkSource::~LinkSource() { stop(); }

void LinkSource::start() {
  session_->link.enableStartStopSync(true);
  session_->link.enable(true);
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void LinkSource::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
}

void LinkSource::set_following(bool f) { session_->following.store(f); }

void LinkSource::run() {
  ableton::Link& link = session_->link;
  BeatGrid g;
  g.meter = quantum_;
  bool was_playing = false, transport = false;
  while (running_.load(std::memory_order_relaxed)) {
    const std::int64_t m0 = raw_clock_us();
    const auto now = link.clock().micros();
    const std::int64_t m1 = raw_clock_us();
    const auto state = link.captureAppSessionState();
    const std::size_t peers = link.numPeers();
    const bool playing = state.isPlaying();
    if (playing && !was_playing && peers > 0) transport = true;
    was_playing = playing;
    // Link's clock is the engine's on Linux; whatever differs, the read straddled by two of ours says.
    g.ref_us = (m0 + m1) / 2;
    g.beat = state.beatAtTime(now, quantum_);
    g.bpm = state.tempo();
    g.present = peers > 0;
    g.playing = g.present && (transport ? playing : true);
    g.transport = transport;
    cell_.write(g);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace d2m
