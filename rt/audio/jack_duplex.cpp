#include "jack_duplex.hpp"

#include <jack/jack.h>

#include <cerrno>
#include <cstring>

#include "jack_client.hpp"
#include "rt/core/error.hpp"

namespace d2m {

JackDuplex::JackDuplex(const std::string& name) : name_(name) {
  client_ = open_jack_client(name);
  rate_ = jack_get_sample_rate(client_);
  period_ = static_cast<int>(jack_get_buffer_size(client_));
  in_ = jack_port_register(client_, "in", JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
  out_ = jack_port_register(client_, "out", JACK_DEFAULT_AUDIO_TYPE, JackPortIsOutput, 0);
  if (!in_ || !out_) {
    jack_client_close(client_);
    client_ = nullptr;
    throw InputError("cannot register the JACK ports of " + name);
  }
  jack_set_process_callback(client_, &JackDuplex::on_process, this);
  jack_set_xrun_callback(client_, [](void* a) { static_cast<JackDuplex*>(a)->xruns_.fetch_add(1); return 0; }, this);
  jack_set_buffer_size_callback(client_, [](jack_nframes_t n, void* a) { static_cast<JackDuplex*>(a)->period_ = static_cast<int>(n); return 0; }, this);
  jack_on_info_shutdown(client_, [](jack_status_t, const char*, void* a) { static_cast<JackDuplex*>(a)->alive_ = false; }, this);
}

JackDuplex::~JackDuplex() { stop(); }

void JackDuplex::start(DuplexCallback cb, const std::string& play_to, const std::string& listen_to, bool software_loop) {
  callback_ = std::move(cb);
  alive_ = true;
  if (jack_activate(client_) != 0) throw InputError("cannot activate the JACK client");
  auto connect = [&](const std::string& from, const std::string& to) {
    const int r = jack_connect(client_, from.c_str(), to.c_str());
    if (r != 0 && r != EEXIST) throw InputError("cannot connect JACK port " + from + " to " + to);
  };
  const std::string out = jack_port_name(out_), in = jack_port_name(in_);
  if (software_loop) connect(out, in);
  if (!play_to.empty()) connect(out, resolve_jack_port(client_, play_to, JackPortIsInput));
  if (!listen_to.empty()) connect(resolve_jack_port(client_, listen_to, JackPortIsOutput), in);
  ready_.store(true, std::memory_order_release);  // from the next period on, with every connection made
}

void JackDuplex::stop() {
  if (!client_) return;
  ready_ = false;
  gate_.close();
  if (alive_) jack_deactivate(client_);
  jack_client_close(client_);
  client_ = nullptr;
  alive_ = false;
}

void JackDuplex::check_ports(const std::string& play_to, const std::string& listen_to) const {
  if (!play_to.empty()) resolve_jack_port(client_, play_to, JackPortIsInput);
  if (!listen_to.empty()) resolve_jack_port(client_, listen_to, JackPortIsOutput);
}

bool JackDuplex::input_connected() const { return client_ && alive_ && jack_port_connected(in_) > 0; }

int JackDuplex::capture_latency_frames() const {
  if (!client_) return 0;
  jack_latency_range_t r{};
  jack_port_get_latency_range(in_, JackCaptureLatency, &r);
  return static_cast<int>(r.max);
}

int JackDuplex::playback_latency_frames() const {
  if (!client_) return 0;
  jack_latency_range_t r{};
  jack_port_get_latency_range(out_, JackPlaybackLatency, &r);
  return static_cast<int>(r.max);
}

int JackDuplex::on_process(unsigned nframes, void* arg) {
  auto* self = static_cast<JackDuplex*>(arg);
  if (!self->gate_.enter()) return 0;
  self->process(nframes);
  self->gate_.leave();
  return 0;
}

void JackDuplex::process(unsigned nframes) {
  auto* out = static_cast<float*>(jack_port_get_buffer(out_, nframes));
  const auto* in = static_cast<const float*>(jack_port_get_buffer(in_, nframes));
  if (!ready_.load(std::memory_order_acquire)) {
    std::memset(out, 0, nframes * sizeof(float));
    return;
  }
  callback_(in, out, static_cast<int>(nframes));
}

}  // namespace d2m
