#pragma once
// The MIDI clock beat source: a JACK client with one MIDI input port ("clock_in") connected to a clock
// sender (a mixer, a drum machine, a DAW, Debian's jack_midi_clock). 24 clocks a quarter note; Start
// (the next clock is the song's first downbeat), Stop, Continue and Song Position Pointer (in sixteenths:
// six clocks each). Each clock's time is its JACK frame (the cycle's frame plus the event's offset, as a
// sample of that cycle's audio input), carried onto the engine's clock.
//
// Phase exact, tempo smoothed: a least-squares line through the last two beats' clocks (tick index
// against time) gives both, so that a sender's jitter averages out while every 24th clock stays the
// beat; a clock that leaves the line by more than a quarter tick three times running (a tempo change)
// starts the line afresh (on the tempo before until six clocks give it a new one). The line is drawn in
// JACK frames too, which the engine maps exactly when its audio input is JACK.
//
// The process callback allocates nothing, locks nothing, makes no system call.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "beat_source.hpp"
#include "rt/audio/jack_client.hpp"

typedef struct _jack_client jack_client_t;
typedef struct _jack_port jack_port_t;

namespace d2m {

// The clock's arithmetic, without JACK: fed one message at a time, publishes grids.
class MidiClockFollower {
 public:
  explicit MidiClockFollower(int beats_per_bar = 4, double rate = 48000) : meter_(beats_per_bar < 1 ? 4 : beats_per_bar), rate_(rate) {
    grid_.has_frame = true, grid_.frame_rate = rate;
  }
  // One MIDI message (status byte and data) at `us` on the engine's clock and JACK frame `frame`; true
  // when the grid changed.
  bool message(const unsigned char* bytes, std::size_t size, std::int64_t us, std::uint32_t frame);
  // Called every cycle: true when the clock has just gone quiet (no clock for 0.5 s).
  bool idle(std::int64_t now_us);
  const BeatGrid& grid() const { return grid_; }
  std::uint64_t clocks() const { return clocks_; }

 private:
  void restart_fit() { n_ = 0, at_ = 0, off_line_ = 0; }
  void publish(std::int64_t tick, std::int64_t us, std::uint32_t frame);
  int meter_;
  double rate_;
  BeatGrid grid_;
  std::int64_t next_tick_ = 0;  // the song position of the next clock, in clocks
  bool stopped_ = false;
  std::int64_t last_us_ = 0;
  std::uint64_t clocks_ = 0;
  static constexpr int kFit = 48;
  std::array<std::int64_t, kFit> tick_{}, us_{};
  std::array<std::uint32_t, kFit> frame_{};
  int n_ = 0, at_ = 0, off_line_ = 0;
  double fit_a_ = 0, fit_b_ = 0;  // us = a + b * (tick - tick of the newest)
  double fr_a_ = 0, fr_b_ = 0;    // the same in JACK frames
};

class MidiClockSource : public BeatSource {
 public:
  // Opens a JACK client (throws InputError when no server runs); `connect_to` names the sender's MIDI
  // output port (jack_lsp), "system" the first physical MIDI capture port.
  MidiClockSource(const std::string& client_name, const std::string& connect_to, int beats_per_bar);
  ~MidiClockSource() override;
  BeatSourceKind kind() const override { return BeatSourceKind::MidiClock; }
  void start() override;
  void stop() override;
  std::uint64_t clocks() const { return clocks_.load(); }

 private:
  static int on_process(unsigned nframes, void* self);
  void process(unsigned nframes);
  std::string connect_;
  jack_client_t* client_ = nullptr;
  std::atomic<jack_port_t*> port_{nullptr};
  MidiClockFollower follower_;
  std::atomic<std::uint64_t> clocks_{0};
  ProcessGate gate_;
  bool active_ = false;
};

}  // namespace d2m
