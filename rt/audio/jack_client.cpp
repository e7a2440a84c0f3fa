#include "jack_client.hpp"

#include <jack/jack.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "library_messages.hpp"
#include "rt/core/error.hpp"
#include "rt/core/raw_clock.hpp"

namespace d2m {

jack_client_t* open_jack_client(const std::string& name) {
  // libjack prints its own complaints when no server is there; ours below is the one that says what to do.
  route_audio_library_messages();
  jack_status_t status{};
  jack_client_t* c = jack_client_open(name.c_str(), JackNoStartServer, &status);
  if (!c) throw InputError("cannot reach a JACK server (is jackd running?), status 0x" + std::to_string(static_cast<unsigned>(status)));
  return c;
}

std::string resolve_jack_port(jack_client_t* c, const std::string& want, unsigned long flags) {
  if (want != "system") {
    if (!jack_port_by_name(c, want.c_str())) throw InputError("JACK has no port named " + want + " (see jack_lsp)");
    return want;
  }
  const char** ports = jack_get_ports(c, nullptr, JACK_DEFAULT_AUDIO_TYPE, JackPortIsPhysical | flags);
  if (!ports || !ports[0]) {
    if (ports) jack_free(ports);
    throw InputError("JACK has no physical ports to connect to");
  }
  std::string p = ports[0];
  jack_free(ports);
  return p;
}

std::int64_t jack_time_on_raw_clock(std::uint64_t jack_time_us) {
  const std::int64_t raw_now = raw_clock_us();
  const auto age = static_cast<std::int64_t>(jack_get_time()) - static_cast<std::int64_t>(jack_time_us);
  return raw_now - age;
}

std::uint32_t JackCycles::missed(std::uint32_t frame, std::uint32_t nframes) {
  const std::uint32_t gap = frame - next_;  // JACK's frames wrap at 2^32, and so does this
  const bool first = !started_;
  started_ = true;
  next_ = frame + nframes;
  return first || gap >= 0x80000000u ? 0 : gap;
}

std::uint32_t JackCycles::hand_gap(const AudioCallback& callback, std::uint32_t frames, std::int64_t capture_us) const {
  const std::uint32_t heard = std::min(frames, static_cast<std::uint32_t>(rate_ / 4));
  if (!callback) return heard;
  for (std::uint32_t left = heard; left > 0;) {
    const auto n = std::min(left, 4096u);
    callback(nullptr, 0, static_cast<int>(n), capture_us);
    left -= n;
  }
  return heard;
}

void ProcessGate::close() {
  closed_.store(true);
  for (int i = 0; i < 2000 && busy_.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

}  // namespace d2m
