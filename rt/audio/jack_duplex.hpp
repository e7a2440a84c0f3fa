#pragma once
// A JACK client with one output port ("out") and one input port ("in") served by one callback, for
// measuring a rig: what the callback writes to "out" in a period, and what "in" brings back in the same
// period, share one frame clock. "out" can go to a playback port and "in" come from a capture port (a
// loopback cable), or "out" can be connected straight to "in" (JACK's own loop: one period).
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "jack_client.hpp"

typedef struct _jack_client jack_client_t;
typedef struct _jack_port jack_port_t;

namespace d2m {

// Audio thread: `in` is what arrived this period, `out` what to play; `frames` frames of each.
using DuplexCallback = std::function<void(const float* in, float* out, int frames)>;

class JackDuplex {
 public:
  // Throws InputError when no JACK server is running (it never starts one).
  explicit JackDuplex(const std::string& client_name);
  ~JackDuplex();
  JackDuplex(const JackDuplex&) = delete;
  JackDuplex& operator=(const JackDuplex&) = delete;

  double sample_rate() const { return rate_; }
  int period_frames() const { return period_.load(); }
  // Activates the client and connects: "out" to `play_to`, `listen_to` to "in" ("system": the first
  // physical port; empty: not connected), or "out" to "in" when `software_loop`. Throws InputError for a
  // port that does not exist or cannot be connected.
  void start(DuplexCallback callback, const std::string& play_to, const std::string& listen_to, bool software_loop);
  // The same ports' existence, checked without starting (InputError naming the one that is missing).
  void check_ports(const std::string& play_to, const std::string& listen_to) const;
  void stop();
  bool alive() const { return alive_.load(); }
  // Whether anything is connected to "in" now (a port that vanished leaves it unconnected).
  bool input_connected() const;
  // The latency JACK reports for what feeds "in" (capture side) and what "out" feeds (playback side),
  // in frames: the hardware's share, 0 for a software loop.
  int capture_latency_frames() const;
  int playback_latency_frames() const;
  std::uint64_t xruns() const { return xruns_.load(); }

 private:
  static int on_process(unsigned nframes, void* self);
  void process(unsigned nframes);

  std::string name_;
  jack_client_t* client_ = nullptr;
  jack_port_t* in_ = nullptr;
  jack_port_t* out_ = nullptr;
  double rate_ = 0;
  std::atomic<int> period_{0};
  DuplexCallback callback_;
  std::atomic<bool> alive_{false}, ready_{false};
  std::atomic<std::uint64_t> xruns_{0};
  ProcessGate gate_;
};

}  // namespace d2m
