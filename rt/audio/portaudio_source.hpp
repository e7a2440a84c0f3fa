#pragma once
// PortAudio input: a capture device chosen by index or by (part of) its name, non-interleaved float,
// mono or stereo. A device that vanishes mid-stream ends the stream; alive() turns false and the engine
// holds over.
#include <atomic>
#include <string>

#include "audio_source.hpp"
#include "portaudio_devices.hpp"

namespace d2m {

class PortAudioSource : public AudioSource {
 public:
  // `device`: an index, a name or part of one, or "default". Throws InputError if none matches or the
  // device cannot capture.
  PortAudioSource(const std::string& device, double rate, int period);
  ~PortAudioSource() override;
  double sample_rate() const override { return rate_; }
  int period_frames() const override { return period_; }
  void start(AudioCallback callback) override;
  void stop() override;
  bool alive() const override;
  std::string describe() const override { return "PortAudio device " + name_; }
  std::uint64_t xruns() const override { return xruns_.load(); }

 private:
  static int on_audio(const void* in, void* out, unsigned long frames, const void* time, unsigned long flags, void* self);
  void* stream_ = nullptr;
  std::string name_;
  double rate_;
  int period_;
  int channels_ = 1;
  AudioCallback callback_;
  std::atomic<std::uint64_t> xruns_{0};
};

}  // namespace d2m
