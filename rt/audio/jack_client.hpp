#pragma once
// What every d2m JACK client shares: opening one (never starting a server), and naming a port to connect
// to ("system": the first physical port of the right direction).
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "audio_source.hpp"

typedef struct _jack_client jack_client_t;

namespace d2m {

// Throws InputError when no JACK server is running.
jack_client_t* open_jack_client(const std::string& name);
// `flags`: JackPortIsInput or JackPortIsOutput, the direction of the port wanted. Throws InputError for a
// port that does not exist.
std::string resolve_jack_port(jack_client_t* client, const std::string& want, unsigned long flags);
// A JACK time (jack_frames_to_time, on the server's clock: CLOCK_MONOTONIC_RAW in current JACK2,
// CLOCK_MONOTONIC in older releases, a cycle counter or HPET with jackd -c) on the engine's clock
// (rt/core/raw_clock.hpp), carried over as its age against JACK's now, so that it holds whichever clock
// the server keeps. Safe in a process callback.
std::int64_t jack_time_on_raw_clock(std::uint64_t jack_time_us);

// JACK2 stops a client's process thread with an asynchronous pthread_cancel when the client is
// deactivated or closed. Cancelled in the middle of C++ code, the thread's unwinding ends in
// std::terminate (seen under ThreadSanitizer, where a callback is slow enough to be caught in it). So a
// client closes this gate first, which waits for the callback in flight to leave our code, and only
// then deactivates: JACK then cancels its thread in JACK's own wait.
class ProcessGate {
 public:
  // In the process callback, before any of our work: false once closed (do nothing, return); else
  // call leave() when done.
  bool enter() {
    busy_.store(true);
    if (!closed_.load()) return true;
    busy_.store(false);
    return false;
  }
  void leave() { busy_.store(false); }
  // From the thread that will deactivate the client: no callback runs our code once this returns
  // (it waits at most two seconds for one in flight).
  void close();

 private:
  std::atomic<bool> busy_{false}, closed_{false};  // sequentially consistent: each sees the other's store
};

// A client's cycles against JACK's frame clock. When the client is not scheduled in time, the server
// runs its cycles without it, and their audio is gone for it. Time-keeping clients (the input, the
// player) then act as a band would: the song goes on, and the engine is handed the missed cycles as a
// gap (AudioCallback with no channels), so that its audio clock stays JACK's frame clock and its tracker
// takes them as time that passed. Otherwise every beat after a miss is reported, and published to Link,
// early by the frames missed. Used from the process callback only.
class JackCycles {
 public:
  explicit JackCycles(double rate) : rate_(rate) {}
  // Frames JACK went on without this client before the cycle that starts at `frame` (0 on the first).
  std::uint32_t missed(std::uint32_t frame, std::uint32_t nframes);
  // Hands `frames` missed frames to `callback` as gaps (no channels), at most a quarter of a second of
  // them (beyond that the process was stopped or the server stalled, and taking it all would make this
  // cycle late too: the rest is not handed on) in pieces of at most 4096; returns how many it handed.
  // `capture_us`: when the last of them was captured; the earlier pieces get it too, late, which the
  // engine's clock mapping (the least offset) takes as late, never as early.
  std::uint32_t hand_gap(const AudioCallback& callback, std::uint32_t frames, std::int64_t capture_us) const;

 private:
  double rate_;
  bool started_ = false;
  std::uint32_t next_ = 0;  // the frame the next cycle starts at, when none is missed
};

}  // namespace d2m
