#include "jack_source.hpp"

#include <jack/jack.h>

#include <cstring>

#include "audio_file.hpp"
#include "jack_client.hpp"
#include "rt/core/error.hpp"

namespace d2m {

JackSource::JackSource(const std::string& name, const std::string& connect) : name_(name), connect_(connect) {
  client_ = open_jack_client(name);
  rate_ = jack_get_sample_rate(client_);
  cycles_ = JackCycles(rate_);
  period_ = static_cast<int>(jack_get_buffer_size(client_));
  jack_set_process_callback(client_, &JackSource::on_process, this);
  jack_set_xrun_callback(client_, &JackSource::on_xrun, this);
  jack_set_buffer_size_callback(client_, &JackSource::on_buffer_size, this);
  jack_on_info_shutdown(client_, [](jack_status_t, const char*, void* a) { static_cast<JackSource*>(a)->alive_ = false; }, this);
}

JackSource::~JackSource() { stop(); }

void JackSource::start(AudioCallback cb) {
  callback_ = std::move(cb);
  alive_ = true;
  if (jack_activate(client_) != 0) throw InputError("cannot activate the JACK client");
  // The port appears only now, with the client active and the engine ready: whoever sees it (a player, a
  // patchbay, the tests) can connect to it at once. (Registered before activation, it was visible while
  // the engine was still being built, and connecting then failed: "d2m-live is not active".)
  jack_port_t* port = jack_port_register(client_, "in", JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
  if (!port) throw InputError("cannot register a JACK input port");
  port_.store(port);
  if (!connect_.empty()) {
    const std::string src = resolve_jack_port(client_, connect_, JackPortIsOutput);
    const int r = jack_connect(client_, src.c_str(), jack_port_name(port));
    if (r != 0 && r != EEXIST) throw InputError("cannot connect JACK port " + src + " to " + jack_port_name(port));
  }
}

void JackSource::stop() {
  if (!client_) return;
  // After the server died the client must still be closed, from a normal thread.
  gate_.close();
  if (alive_) jack_deactivate(client_);
  jack_client_close(client_);
  client_ = nullptr;
  alive_ = false;
}

std::string JackSource::describe() const {
  return "JACK client " + name_ + " at " + std::to_string(static_cast<int>(rate_)) + " Hz, " + std::to_string(period_.load()) + " frames";
}

int JackSource::on_process(unsigned nframes, void* arg) {
  auto* self = static_cast<JackSource*>(arg);
  if (!self->gate_.enter()) return 0;
  self->process(nframes);
  self->gate_.leave();
  return 0;
}

void JackSource::process(unsigned nframes) {
  jack_port_t* port = port_.load(std::memory_order_acquire);
  if (!port) return;  // active, the port not registered yet
  const jack_nframes_t now = jack_last_frame_time(client_);
  if (first_.exchange(false)) origin_ = static_cast<std::int64_t>(now);
  if (const std::uint32_t missed = cycles_.missed(now, nframes)) {
    const std::int64_t ends = jack_time_on_raw_clock(jack_frames_to_time(client_, now - nframes));
    const std::uint32_t heard = cycles_.hand_gap(callback_, missed, ends);
    missed_frames_.fetch_add(missed, std::memory_order_relaxed);
    origin_.fetch_add(missed - heard, std::memory_order_relaxed);
  }
  const float* buf = static_cast<const float*>(jack_port_get_buffer(port, nframes));
  const std::int64_t capture = jack_time_on_raw_clock(jack_frames_to_time(client_, now));
  if (callback_) callback_(&buf, 1, static_cast<int>(nframes), capture);
}

int JackSource::on_buffer_size(unsigned nframes, void* arg) {
  auto* self = static_cast<JackSource*>(arg);
  if (self->period_.exchange(static_cast<int>(nframes)) != static_cast<int>(nframes)) self->period_changes_.fetch_add(1);
  return 0;
}

int JackSource::on_xrun(void* arg) {
  static_cast<JackSource*>(arg)->xruns_.fetch_add(1);
  return 0;
}


JackPlayer::JackPlayer(const std::string& name, const std::string& path, const std::string& connect, double max_seconds)
    : connect_(connect) {
  {
    AudioFileReader probe(path, 48000.0);  // opens and validates the file before we touch JACK
    if (probe.duration_s() > max_seconds)
      throw InputError(path + ": " + std::to_string(static_cast<long>(probe.duration_s())) + " s is longer than the player's limit of " +
                       std::to_string(static_cast<long>(max_seconds)) + " s");
  }
  client_ = open_jack_client(name);
  rate_ = jack_get_sample_rate(client_);
  cycles_ = JackCycles(rate_);
  samples_ = read_audio_mono(path, rate_);
  port_ = jack_port_register(client_, "out", JACK_DEFAULT_AUDIO_TYPE, JackPortIsOutput, 0);
  if (!port_) throw InputError("cannot register a JACK output port");
  jack_set_process_callback(client_, &JackPlayer::on_process, this);
  jack_on_info_shutdown(client_, [](jack_status_t, const char*, void* a) { static_cast<JackPlayer*>(a)->alive_ = false; }, this);
}

JackPlayer::~JackPlayer() { stop(); }

void JackPlayer::stop() {
  if (!client_) return;
  gate_.close();
  if (alive_) jack_deactivate(client_);
  jack_client_close(client_);
  client_ = nullptr;
}

void JackPlayer::start() {
  if (jack_activate(client_) != 0) throw InputError("cannot activate the JACK client");
  if (!connect_.empty()) {
    const std::string dst = resolve_jack_port(client_, connect_, JackPortIsInput);
    const int r = jack_connect(client_, jack_port_name(port_), dst.c_str());
    if (r != 0 && r != EEXIST) throw InputError("cannot connect " + std::string(jack_port_name(port_)) + " to JACK port " + dst);
  }
  playing_ = true;  // from the next cycle on: no sample is lost before the connection exists
}

int JackPlayer::on_process(unsigned nframes, void* arg) {
  auto* self = static_cast<JackPlayer*>(arg);
  if (!self->gate_.enter()) return 0;
  self->process(nframes);
  self->gate_.leave();
  return 0;
}

void JackPlayer::process(unsigned nframes) {
  auto* out = static_cast<float*>(jack_port_get_buffer(port_, nframes));
  if (!playing_.load(std::memory_order_acquire)) {
    std::memset(out, 0, nframes * sizeof(float));
    return;
  }
  size_t pos = pos_.load(std::memory_order_relaxed);
  const jack_nframes_t now = jack_last_frame_time(client_);
  if (first_.exchange(false)) origin_ = static_cast<std::int64_t>(now);
  if (const std::uint32_t missed = cycles_.missed(now, nframes)) {
    pos += missed;  // the song stays on JACK's clock
    const std::int64_t ends = jack_time_on_raw_clock(jack_frames_to_time(client_, now));
    const std::uint32_t heard = cycles_.hand_gap(tap_, missed, ends);
    origin_.fetch_add(missed - heard, std::memory_order_relaxed);
  }
  const size_t n = samples_.size();
  for (unsigned i = 0; i < nframes; ++i) out[i] = pos < n ? samples_[pos++] : 0.0f;
  pos_.store(pos, std::memory_order_relaxed);
  if (tap_) {
    const float* ch = out;
    tap_(&ch, 1, static_cast<int>(nframes), jack_time_on_raw_clock(jack_frames_to_time(client_, now)));
  }
}


}  // namespace d2m
