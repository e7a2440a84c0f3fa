#pragma once
// JACK input: a client with one input port ("in"), optionally connected to a named port, or to the first
// physical capture port when asked for "system". The server's death is noticed (alive() turns false) so
// that the caller can hold over and reconnect; xruns are counted, not fatal.
#include <atomic>
#include <string>
#include <vector>

#include "audio_source.hpp"

typedef struct _jack_client jack_client_t;
typedef struct _jack_port jack_port_t;

namespace d2m {

class JackSource : public AudioSource {
 public:
  // Throws InputError when no JACK server is running (it never starts one).
  JackSource(const std::string& client_name, const std::string& connect_to);
  ~JackSource() override;
  double sample_rate() const override { return rate_; }
  int period_frames() const override { return period_; }
  void start(AudioCallback callback) override;
  void stop() override;
  bool alive() const override { return alive_.load(); }
  std::string describe() const override;
  std::uint64_t xruns() const override { return xruns_.load(); }
  std::int64_t frame_origin() const override { return origin_.load(); }

 private:
  static int on_process(unsigned nframes, void* self);
  static int on_xrun(void* self);

  std::string name_, connect_;
  jack_client_t* client_ = nullptr;
  jack_port_t* port_ = nullptr;
  double rate_ = 0;
  int period_ = 0;
  AudioCallback callback_;
  std::atomic<bool> alive_{false}, first_{true};
  std::atomic<std::uint64_t> xruns_{0};
  std::atomic<std::int64_t> origin_{0};
};

// `d2m play --jack`: plays a file into JACK output ports in real time, connected to the given port.
class JackPlayer {
 public:
  JackPlayer(const std::string& client_name, const std::string& path, const std::string& connect_to, double max_seconds = 3600);
  ~JackPlayer();
  void start();
  bool finished() const { return pos_.load() >= samples_.size() || !alive_.load(); }
  bool server_alive() const { return alive_.load(); }
  double sample_rate() const { return rate_; }
  std::int64_t first_frame() const { return origin_.load(); }

 private:
  static int on_process(unsigned nframes, void* self);
  std::string connect_;
  jack_client_t* client_ = nullptr;
  jack_port_t* port_ = nullptr;
  double rate_ = 0;
  std::vector<float> samples_;
  std::atomic<size_t> pos_{0};
  std::atomic<bool> alive_{true}, first_{true}, playing_{false};
  std::atomic<std::int64_t> origin_{0};
};

}  // namespace d2m
