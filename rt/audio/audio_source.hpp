#pragma once
// What every audio input (JACK, PortAudio, a file played in real time or freewheeling) gives the engine:
// a rate, a callback per period with non-interleaved float channels, and whether it is still alive.
#include <cstdint>
#include <functional>
#include <string>

namespace d2m {

// Called on the source's audio thread: channels[c][i], `frames` frames. It must not allocate or block.
// `capture_us`: when the period's newest sample was captured, on the engine's clock (rt/core/raw_clock.hpp,
// Ableton Link's too), where the source knows it (JACK's cycle start); 0 where it does not.
// `channels` null: a gap of `frames` frames, which the source's clock went on without this process (a
// missed JACK cycle): time that passed, with nothing heard.
using AudioCallback = std::function<void(const float* const* channels, int channel_count, int frames, std::int64_t capture_us)>;

class AudioSource {
 public:
  virtual ~AudioSource() = default;
  virtual double sample_rate() const = 0;
  virtual int period_frames() const = 0;
  virtual void start(AudioCallback callback) = 0;
  virtual void stop() = 0;
  // False once the device or server went away (the engine then holds over) or a file has ended.
  virtual bool alive() const = 0;
  virtual std::string describe() const = 0;
  virtual std::uint64_t xruns() const { return 0; }
  // Input frames the source's clock went on without this process (cycles it missed), handed on as gaps.
  virtual std::uint64_t missed_frames() const { return 0; }
  // The source's own frame clock (JACK frame time) at the engine's first frame from this source; it moves
  // on when the source's clock went on without the engine for longer than it can fill. 0 where there is none.
  virtual std::int64_t frame_origin() const { return 0; }
};

}  // namespace d2m
