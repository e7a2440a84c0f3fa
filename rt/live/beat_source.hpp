#pragma once
// Beat sources other than the audio tracker: the beat the booth already has. Each one (an Ableton Link
// session, a MIDI clock, taps) runs on its own thread and publishes a beat grid, which the engine's
// thread reads without a lock (rt/live/beat_selector decides which source the dancer follows).
//
// A grid says where the beats are: at `ref_us` on the engine's clock (rt/core/raw_clock.hpp) the source
// stands at beat position `beat` (its integer positions are the beats; a position's remainder modulo
// `meter` counts from the bar's first beat), moving at `bpm`. `present`: the source is there (a peer in
// the session, a clock arriving); `playing`: it runs (Link's start/stop, MIDI Start/Stop); `transport`:
// the source says whether it plays (a Link session without start/stop sync does not).
#include <atomic>
#include <cstdint>

namespace d2m {

struct BeatGrid {
  bool present = false, playing = false, transport = true;
  std::int64_t ref_us = 0;
  double beat = 0;
  double bpm = 0;
  int meter = 4;
  std::uint32_t version = 0;  // moves on with every grid written (a new tap, a Start)
  // A JACK source's grid also says where it stands in JACK frames (`ref_frame`, JACK's 32-bit frame
  // clock, at the same beat position): with a JACK audio input the engine's audio clock is JACK's frame
  // clock, and the frames map exactly, where a loaded server's frame clock can part from the wall clock.
  bool has_frame = false;
  std::uint32_t ref_frame = 0;
  double frame_rate = 48000;
  // The beat's time on the engine's clock for beat position `b`.
  double time_us_of(double b) const { return static_cast<double>(ref_us) + (b - beat) * 60e6 / bpm; }
  double beat_at_us(double us) const { return beat + (us - static_cast<double>(ref_us)) * bpm / 60e6; }
};

// One grid, written by one thread and read by another: a seqlock over atomics (no lock, no allocation).
class GridCell {
 public:
  void write(const BeatGrid& g) {
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    present_.store(g.present, std::memory_order_relaxed), playing_.store(g.playing, std::memory_order_relaxed);
    transport_.store(g.transport, std::memory_order_relaxed);
    ref_us_.store(g.ref_us, std::memory_order_relaxed), beat_.store(g.beat, std::memory_order_relaxed);
    bpm_.store(g.bpm, std::memory_order_relaxed), meter_.store(g.meter, std::memory_order_relaxed);
    version_.store(g.version, std::memory_order_relaxed);
    has_frame_.store(g.has_frame, std::memory_order_relaxed), ref_frame_.store(g.ref_frame, std::memory_order_relaxed);
    frame_rate_.store(g.frame_rate, std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }
  BeatGrid read() const {
    BeatGrid g;
    for (;;) {
      const std::uint32_t a = seq_.load(std::memory_order_acquire);
      if (a & 1u) continue;
      g.present = present_.load(std::memory_order_relaxed), g.playing = playing_.load(std::memory_order_relaxed);
      g.transport = transport_.load(std::memory_order_relaxed);
      g.ref_us = ref_us_.load(std::memory_order_relaxed), g.beat = beat_.load(std::memory_order_relaxed);
      g.bpm = bpm_.load(std::memory_order_relaxed), g.meter = meter_.load(std::memory_order_relaxed);
      g.version = version_.load(std::memory_order_relaxed);
      g.has_frame = has_frame_.load(std::memory_order_relaxed), g.ref_frame = ref_frame_.load(std::memory_order_relaxed);
      g.frame_rate = frame_rate_.load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == a) return g;
    }
  }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<bool> present_{false}, playing_{false}, transport_{true};
  std::atomic<std::int64_t> ref_us_{0};
  std::atomic<double> beat_{0}, bpm_{0};
  std::atomic<int> meter_{4};
  std::atomic<std::uint32_t> version_{0};
  std::atomic<bool> has_frame_{false};
  std::atomic<std::uint32_t> ref_frame_{0};
  std::atomic<double> frame_rate_{48000};
};

enum class BeatSourceKind : int { Audio = 0, Link = 1, MidiClock = 2, Tap = 3, Auto = 4 };
inline constexpr int kBeatSourceKinds = 4;  // the sources (Auto chooses among them)

inline const char* beat_source_name(BeatSourceKind k) {
  switch (k) {
    case BeatSourceKind::Audio: return "audio";
    case BeatSourceKind::Link: return "link";
    case BeatSourceKind::MidiClock: return "midi-clock";
    case BeatSourceKind::Tap: return "tap";
    case BeatSourceKind::Auto: return "auto";
  }
  return "?";
}
// False for a name that is none of them.
inline bool parse_beat_source(const char* name, BeatSourceKind& out) {
  for (int k = 0; k <= static_cast<int>(BeatSourceKind::Auto); ++k) {
    const char* n = beat_source_name(static_cast<BeatSourceKind>(k));
    const char* a = name;
    const char* b = n;
    while (*a && *a == *b) ++a, ++b;
    if (*a == 0 && *b == 0) return out = static_cast<BeatSourceKind>(k), true;
  }
  return false;
}

class BeatSource {
 public:
  virtual ~BeatSource() = default;
  virtual BeatSourceKind kind() const = 0;
  virtual void start() {}
  virtual void stop() {}
  // Any thread: the newest grid.
  BeatGrid grid() const { return cell_.read(); }

 protected:
  GridCell cell_;
};

// What a user asks of the beat from any thread (viewer keys, OSC in): moved by atomics, taken by the
// engine's thread.
class BeatControl {
 public:
  void nudge_ms(double ms) { nudge_us_.fetch_add(static_cast<std::int64_t>(ms * 1000.0), std::memory_order_relaxed); }
  void downbeat(std::int64_t at_us) { downbeat_us_.store(at_us, std::memory_order_relaxed); }
  void select(BeatSourceKind k) { select_.store(static_cast<int>(k), std::memory_order_relaxed); }
  // The engine's thread: what was asked since the last call.
  std::int64_t take_nudge_us() { return nudge_us_.exchange(0, std::memory_order_relaxed); }
  std::int64_t take_downbeat_us() { return downbeat_us_.exchange(0, std::memory_order_relaxed); }
  int take_select() { return select_.exchange(-1, std::memory_order_relaxed); }

 private:
  std::atomic<std::int64_t> nudge_us_{0}, downbeat_us_{0};
  std::atomic<int> select_{-1};
};

}  // namespace d2m
