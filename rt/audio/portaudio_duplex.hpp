#pragma once
// A PortAudio device played and heard in one callback, for measuring a rig through a sound card (or
// any host API PortAudio has: ALSA, JACK): what the callback writes to the first output channel in a
// period, and what the first input channel brings back in the same period, share one frame clock.
#include <atomic>
#include <cstdint>
#include <string>

#include "jack_duplex.hpp"  // DuplexCallback

namespace d2m {

class PortAudioDuplex {
 public:
  // `device`: as d2m devices lists it (index, name or part of one, "default"); it needs an input and an
  // output. `rate` 0: the device's default. Throws InputError when it cannot be opened.
  PortAudioDuplex(const std::string& device, double rate, int period);
  ~PortAudioDuplex();
  PortAudioDuplex(const PortAudioDuplex&) = delete;
  PortAudioDuplex& operator=(const PortAudioDuplex&) = delete;

  double sample_rate() const { return rate_; }
  int period_frames() const { return period_; }
  const std::string& name() const { return name_; }
  void start(DuplexCallback callback);
  void stop();
  bool alive() const;
  // The latencies PortAudio reports for the open stream, in frames.
  int capture_latency_frames() const { return capture_; }
  int playback_latency_frames() const { return playback_; }
  std::uint64_t xruns() const { return xruns_.load(); }

 private:
  static int on_audio(const void* in, void* out, unsigned long frames, const void* time, unsigned long flags, void* self);
  void* stream_ = nullptr;
  std::string name_;
  double rate_ = 0;
  int period_ = 0, capture_ = 0, playback_ = 0;
  DuplexCallback callback_;
  std::atomic<std::uint64_t> xruns_{0};
};

}  // namespace d2m
