#pragma once
// Ableton Link: joins the Link session on the local network and publishes the tempo and beat phase the
// engine hears, with the bar as the quantum, so that every Link app (Resolume, TouchDesigner, Ableton
// Live ...) follows the band. d2m leads: on every beat it sets the session's tempo and maps its beat
// to the beat's time (Link's forceBeatAtTime, which Link documents for bridging an external clock into
// a session) — the music is the clock, not the other peers. Link runs on this output's own thread.
// When d2m follows the session (the Link beat source, rt/live/link_source), it publishes nothing.
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <cstdint>
#include <memory>
#include <thread>

#include <utility>
#include <vector>

#include "rt/live/event_queue.hpp"


namespace d2m {

class LiveEngine;
struct LinkSession;

class LinkOutput {
 public:
  // Beat times are mapped from the engine's audio clock (its callbacks' times) to Link's clock.
  // `session`: the process's Link peer, shared with the Link beat source (null: one of its own).
  LinkOutput(const LiveEngine& engine, double input_rate, std::shared_ptr<LinkSession> session = nullptr);
  ~LinkOutput();
  LinkOutput(const LinkOutput&) = delete;
  LinkOutput& operator=(const LinkOutput&) = delete;

  void start();
  void stop();
  // From one producer thread (the engine's): queued; dropped when full.
  void notify(const MusicEvent& e);
  std::size_t peers() const;
  std::uint64_t beats_published() const { return published_.load(); }
  // Link's clock (microseconds) at the engine's audio time `t`; 0 before the first callback.
  std::int64_t host_micros_at(double t) const;

 private:
  void run();
  std::shared_ptr<LinkSession> session_;
  const LiveEngine& engine_;
  double rate_;
  boost::lockfree::spsc_queue<MusicEvent, boost::lockfree::capacity<1024>> events_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> published_{0};
  // Audio time -> Link time: host_us = 1e6 * (t + offset_s_) + mono_to_link_us_. offset_s_ is the least
  // (period's capture time - its audio time) over the last 0.2 s of callbacks: where the source does not
  // give the capture time, a callback's own time can be late, never early, so the least is the truest.
  std::atomic<double> offset_s_{0};
  std::atomic<std::int64_t> mono_to_link_us_{0};
  std::atomic<bool> have_clock_{false};
  std::vector<std::pair<double, double>> recent_;  // (callback time, its offset); this thread only
  std::size_t recent_at_ = 0;
};

}  // namespace d2m
