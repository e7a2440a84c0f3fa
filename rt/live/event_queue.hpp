#pragma once
// Events from the audio callback to the planner: a Boost.Lockfree single-producer single-consumer
// queue of fixed capacity. A full queue drops the event and counts it; it never blocks the callback.
#include <boost/lockfree/spsc_queue.hpp>

#include <atomic>
#include <cstdint>

namespace d2m {

struct MusicEvent {
  enum class Kind : std::uint8_t { Beat, Tempo, Intensity, Downbeat, Segment, Source };
  Kind kind = Kind::Beat;
  std::int64_t frame = 0;   // audio frame (sample index) at which the event was emitted
  double time_s = 0;        // audio time it refers to (for a beat: the predicted beat time)
  double bpm = 0;
  float confidence = 0;
  float value = 0;          // intensity in dB for Intensity events
  // Intensity events: the input level the silence gate sees (dBFS, the loudest hop of the last 1.5 s)
  // and whether it is below the gate (no beats are reported), for stage tools and the log.
  float input_dbfs = -120;
  bool input_quiet = false;
  char label = 0;           // section label for Segment events
  // Source events (rt/live/beat_selector): value is the beat source now followed (BeatSourceKind), label
  // '0' + the one before.
  // Beat and Downbeat events: the beat's place in its bar (1 = downbeat), the bar's index since the
  // tracker locked, and the beats per bar. Tempo events: level_change when the tracker moved to another
  // tempo octave or meter (after sustained evidence), so the planner can plan afresh.
  std::int32_t bar = 0;
  std::int8_t beat_in_bar = 0;
  std::int8_t meter = 0;
  bool level_change = false;
};

template <std::size_t Capacity = 1024>
class EventQueue {
 public:
  // Audio thread: wait-free; false (and one more drop counted) when full.
  bool push(const MusicEvent& e) {
    if (queue_.push(e)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // Consumer thread.
  bool pop(MusicEvent& e) { return queue_.pop(e); }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  boost::lockfree::spsc_queue<MusicEvent, boost::lockfree::capacity<Capacity>> queue_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace d2m
