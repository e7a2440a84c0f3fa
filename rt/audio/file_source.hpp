#pragma once
// A song file as a live input: read (libsndfile), mixed to mono and resampled to `rate`, and handed to the
// callback period by period, either paced by the wall clock (as a sound card would) or in freewheel, as
// fast as the engine keeps up (`between_periods` is called after each period: the engine's catch-up wait).
#include <atomic>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "audio_file.hpp"
#include "audio_source.hpp"

namespace d2m {

class FileSource : public AudioSource {
 public:
  FileSource(const std::string& path, double rate, int period, bool freewheel, std::function<void()> between_periods = {});
  ~FileSource() override;
  double sample_rate() const override { return rate_; }
  int period_frames() const override { return period_; }
  void start(AudioCallback callback) override;
  void stop() override;
  bool alive() const override { return !done_.load(); }
  std::string describe() const override;
  double duration_s() const { return reader_->duration_s(); }
  // True if reading failed (a corrupt file) rather than ending.
  bool failed() const { return failed_.load(); }
  const std::string& error() const { return error_; }

 private:
  std::string path_;
  double rate_;
  int period_;
  bool freewheel_;
  std::function<void()> between_;
  std::unique_ptr<AudioFileReader> reader_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, done_{false}, failed_{false};
  std::string error_;
};

}  // namespace d2m
