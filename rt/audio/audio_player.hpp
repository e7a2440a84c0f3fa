#pragma once
// Plays a song through a PortAudio output device and serves as the master clock of playback: the time
// is the number of frames the device has consumed, so picture follows sound, not the other way round.
#include <atomic>
#include <string>
#include <vector>

namespace d2m {

class AudioPlayer {
 public:
  // Loads the whole song (at most `max_seconds`) at the default output device's rate. Throws InputError
  // if the file does not open, or if there is no output device.
  explicit AudioPlayer(const std::string& path, double max_seconds = 3 * 3600.0);
  ~AudioPlayer();
  AudioPlayer(const AudioPlayer&) = delete;
  AudioPlayer& operator=(const AudioPlayer&) = delete;
  void start();
  double time_s() const { return static_cast<double>(pos_.load()) / rate_; }
  double duration_s() const { return static_cast<double>(samples_.size()) / rate_; }
  void seek(double t);
  void set_paused(bool p) { paused_ = p; }
  // The output device and its host API ("system (JACK Audio Connection Kit)"): PortAudio's default output,
  // which is the JACK server whenever one runs.
  const std::string& output() const { return output_; }

 private:
  static int on_audio(const void*, void* out, unsigned long frames, const void*, unsigned long, void* self);
  std::vector<float> samples_;
  double rate_ = 48000;
  std::string output_;
  void* stream_ = nullptr;
  bool pa_ = false;
  std::atomic<size_t> pos_{0};
  std::atomic<bool> paused_{false};
};

}  // namespace d2m
