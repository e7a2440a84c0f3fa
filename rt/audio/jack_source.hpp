#pragma once
// JACK input: a client with one input port ("in"), optionally connected to a named port, or to the first
// physical capture port when asked for "system". The server's death is noticed (alive() turns false) so
// that the caller can hold over and reconnect; xruns are counted, not fatal.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "audio_source.hpp"
#include "jack_client.hpp"

typedef struct _jack_client jack_client_t;
typedef struct _jack_port jack_port_t;

namespace d2m {

class JackSource : public AudioSource {
 public:
  // Throws InputError when no JACK server is running (it never starts one).
  JackSource(const std::string& client_name, const std::string& connect_to);
  ~JackSource() override;
  double sample_rate() const override { return rate_; }
  int period_frames() const override { return period_.load(); }
  // How often the server changed its buffer size while we listened (the analyzer takes any size).
  int period_changes() const { return period_changes_.load(); }
  void start(AudioCallback callback) override;
  void stop() override;
  bool alive() const override { return alive_.load(); }
  std::string describe() const override;
  std::uint64_t xruns() const override { return xruns_.load(); }
  std::uint64_t missed_frames() const override { return missed_frames_.load(); }
  std::int64_t frame_origin() const override { return origin_.load(); }

 private:
  static int on_process(unsigned nframes, void* self);
  void process(unsigned nframes);
  static int on_xrun(void* self);
  static int on_buffer_size(unsigned nframes, void* self);

  std::string name_, connect_;
  jack_client_t* client_ = nullptr;
  std::atomic<jack_port_t*> port_{nullptr};  // registered in start(), once the client is active
  double rate_ = 0;
  std::atomic<int> period_{0}, period_changes_{0};
  AudioCallback callback_;
  std::atomic<bool> alive_{false}, first_{true};
  std::atomic<std::uint64_t> xruns_{0}, missed_frames_{0};
  std::atomic<std::int64_t> origin_{0};
  JackCycles cycles_{48000};  // at the server's rate once the client is open
  ProcessGate gate_;
};

// `d2m play --jack`: plays a file into JACK output ports in real time, connected to the given port.
// With a tap, every period it plays is also handed to the tap (so that `d2m live --file SONG --play-jack`
// dances to exactly what the room hears, on JACK's clock).
class JackPlayer {
 public:
  JackPlayer(const std::string& client_name, const std::string& path, const std::string& connect_to, double max_seconds = 3600);
  ~JackPlayer();
  void set_tap(AudioCallback tap) { tap_ = std::move(tap); }
  void start();
  // Stops the callbacks (the tap is not called again) and leaves JACK.
  void stop();
  bool finished() const { return pos_.load() >= samples_.size() || !alive_.load(); }
  bool server_alive() const { return alive_.load(); }
  double sample_rate() const { return rate_; }
  std::int64_t first_frame() const { return origin_.load(); }

 private:
  static int on_process(unsigned nframes, void* self);
  void process(unsigned nframes);
  std::string connect_;
  jack_client_t* client_ = nullptr;
  jack_port_t* port_ = nullptr;
  double rate_ = 0;
  std::vector<float> samples_;
  std::atomic<size_t> pos_{0};
  std::atomic<bool> alive_{true}, first_{true}, playing_{false};
  std::atomic<std::int64_t> origin_{0};
  JackCycles cycles_{48000};  // at the server's rate once the client is open
  ProcessGate gate_;
  AudioCallback tap_;
  friend class JackPlaySource;
};

// A song played into JACK as the live input: the engine hears each period as it goes out.
class JackPlaySource : public AudioSource {
 public:
  JackPlaySource(const std::string& client_name, const std::string& path, const std::string& connect_to)
      : player_(client_name, path, connect_to) {}
  double sample_rate() const override { return player_.sample_rate(); }
  int period_frames() const override { return 4096; }
  void start(AudioCallback callback) override {
    player_.set_tap(std::move(callback));
    player_.start();
  }
  void stop() override { player_.stop(); }
  bool alive() const override { return !player_.finished(); }
  bool server_alive() const { return player_.server_alive(); }
  std::string describe() const override { return "a song played into JACK at " + std::to_string(static_cast<int>(player_.sample_rate())) + " Hz"; }
  std::int64_t frame_origin() const override { return player_.first_frame(); }

 private:
  JackPlayer player_;
};

}  // namespace d2m
