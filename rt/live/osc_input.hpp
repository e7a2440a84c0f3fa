#pragma once
// OSC in, for a VJ's controller (TouchOSC on a phone, a MIDI pad through an OSC bridge): a UDP socket
// on [HOST:]PORT read by its own thread, each packet parsed by liblo. PREFIX/tap and PREFIX/downbeat
// (no argument, or a number: a button's press, above 0, counts; its release, 0, does not),
// PREFIX/nudge (one number, milliseconds, at most a second either way; later is positive) and
// PREFIX/source (one string: audio, link, midi-clock, tap or auto). Anything else — a malformed packet,
// another address, wrong arguments — is ignored with one log line (at most one a second, the rest
// counted), and changes nothing. Bundles are taken apart (their time tags are not waited for).
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "beat_source.hpp"

namespace d2m {

class TapSource;

class OscInput {
 public:
  // Throws InputError for an unusable address or a port that cannot be bound.
  OscInput(const std::string& where, const std::string& prefix, TapSource& tap, BeatControl& control, bool verbose);
  ~OscInput();
  OscInput(const OscInput&) = delete;
  OscInput& operator=(const OscInput&) = delete;
  void start();
  void stop();
  int port() const { return port_; }
  std::uint64_t taken() const { return taken_.load(); }
  std::uint64_t ignored() const { return ignored_.load(); }

 private:
  void run();
  void packet(const char* data, std::size_t size, std::int64_t at_us, int depth);
  void message(const char* data, std::size_t size, std::int64_t at_us);
  void ignore(const std::string& why);

  std::string prefix_;
  TapSource& tap_;
  BeatControl& control_;
  bool verbose_;
  int fd_ = -1, port_ = 0;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> taken_{0}, ignored_{0};
  std::int64_t last_said_us_ = 0;
  std::uint64_t unsaid_ = 0;
};

}  // namespace d2m
