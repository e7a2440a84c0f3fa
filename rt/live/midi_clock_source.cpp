#include "midi_clock_source.hpp"

#include <jack/jack.h>
#include <jack/midiport.h>

#include <cerrno>
#include <cmath>

#include "rt/core/error.hpp"

namespace d2m {

void MidiClockFollower::publish(std::int64_t tick, std::int64_t us, std::uint32_t frame) {
  // The lines through the clocks of the fit window: us = a + b * (tick - newest tick), and in frames.
  tick_[static_cast<size_t>(at_)] = tick, us_[static_cast<size_t>(at_)] = us, frame_[static_cast<size_t>(at_)] = frame;
  at_ = (at_ + 1) % kFit;
  if (n_ < kFit) ++n_;
  // Too few clocks for a tempo of their own: on the tempo before (a Start, a tempo change), if any.
  const int need = fit_b_ > 0 ? 6 : 2;
  if (n_ >= need) {
    double st = 0, su = 0, sf = 0, stt = 0, stu = 0, stf = 0;
    for (int i = 0; i < n_; ++i) {
      const double x = static_cast<double>(tick_[static_cast<size_t>(i)] - tick), y = static_cast<double>(us_[static_cast<size_t>(i)] - us);
      const double z = static_cast<double>(static_cast<std::int32_t>(frame_[static_cast<size_t>(i)] - frame));
      st += x, su += y, sf += z, stt += x * x, stu += x * y, stf += x * z;
    }
    const double d = n_ * stt - st * st;
    if (d > 0) {
      fit_b_ = (n_ * stu - st * su) / d, fit_a_ = (su - fit_b_ * st) / n_;
      fr_b_ = (n_ * stf - st * sf) / d, fr_a_ = (sf - fr_b_ * st) / n_;
    }
  } else {
    fit_a_ = fr_a_ = 0;
  }
  if (fit_b_ <= 0 || fr_b_ <= 0) return;
  grid_.ref_us = us + static_cast<std::int64_t>(std::llround(fit_a_));
  grid_.ref_frame = frame + static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(fr_a_)));
  grid_.beat = static_cast<double>(tick) / 24.0;
  grid_.bpm = 60.0 * rate_ / (24.0 * fr_b_);
  grid_.meter = meter_;
}

bool MidiClockFollower::message(const unsigned char* b, std::size_t size, std::int64_t us, std::uint32_t frame) {
  if (size < 1) return false;
  switch (b[0]) {
    case 0xF8: {  // clock
      ++clocks_;
      last_us_ = us;
      const bool was_present = grid_.present;
      grid_.present = true;
      if (stopped_) {
        if (!was_present) return true;
        return false;  // stopped: the song position stays
      }
      // A clock well off the line (three running) is a new tempo: the fit starts afresh from it.
      if (n_ >= 3 && fr_b_ > 0) {
        const size_t newest = static_cast<size_t>((at_ + kFit - 1) % kFit);
        const double expect = fr_a_ + fr_b_ * static_cast<double>(next_tick_ - tick_[newest]);
        if (std::abs(static_cast<double>(static_cast<std::int32_t>(frame - frame_[newest])) - expect) > 0.25 * fr_b_) {
          if (++off_line_ >= 3) {
            const std::int64_t t0 = tick_[newest], u0 = us_[newest];
            const std::uint32_t f0 = frame_[newest];
            restart_fit();
            tick_[0] = t0, us_[0] = u0, frame_[0] = f0, n_ = 1, at_ = 1;
          }
        } else {
          off_line_ = 0;
        }
      }
      grid_.playing = true;
      publish(next_tick_++, us, frame);
      ++grid_.version;
      return true;
    }
    case 0xFA:  // start: the next clock is the song's first beat
      next_tick_ = 0, stopped_ = false;
      restart_fit();
      ++grid_.version;
      return false;
    case 0xFB:  // continue, from the song position
      stopped_ = false;
      restart_fit();
      return false;
    case 0xFC:  // stop
      stopped_ = true;
      grid_.playing = false;
      ++grid_.version;
      return true;
    case 0xF2:  // song position pointer: 14 bits of sixteenths
      if (size >= 3) {
        next_tick_ = 6 * ((static_cast<std::int64_t>(b[2] & 0x7F) << 7) | (b[1] & 0x7F));
        restart_fit();
      }
      return false;
    default: return false;
  }
}

bool MidiClockFollower::idle(std::int64_t now_us) {
  if (!grid_.present || now_us - last_us_ < 500000) return false;
  grid_.present = grid_.playing = false;
  restart_fit();
  ++grid_.version;
  return true;
}

MidiClockSource::MidiClockSource(const std::string& name, const std::string& connect, int beats_per_bar)
    : connect_(connect) {
  client_ = open_jack_client(name);
  follower_ = MidiClockFollower(beats_per_bar, jack_get_sample_rate(client_));
  jack_set_process_callback(client_, &MidiClockSource::on_process, this);
  cell_.write(follower_.grid());
}

MidiClockSource::~MidiClockSource() { stop(); }

void MidiClockSource::start() {
  if (jack_activate(client_) != 0) throw InputError("cannot activate the JACK client for the MIDI clock");
  active_ = true;
  jack_port_t* port = jack_port_register(client_, "clock_in", JACK_DEFAULT_MIDI_TYPE, JackPortIsInput, 0);
  if (!port) throw InputError("cannot register a JACK MIDI input port");
  port_.store(port);
  std::string src = connect_;
  if (src == "system") {
    const char** ports = jack_get_ports(client_, nullptr, JACK_DEFAULT_MIDI_TYPE, JackPortIsPhysical | JackPortIsOutput);
    if (!ports || !ports[0]) {
      if (ports) jack_free(ports);
      throw InputError("--midi-clock-in system: JACK has no physical MIDI capture port");
    }
    src = ports[0];
    jack_free(ports);
  } else if (!jack_port_by_name(client_, src.c_str())) {
    throw InputError("--midi-clock-in: JACK has no port named " + src + " (see jack_lsp)");
  }
  const int r = jack_connect(client_, src.c_str(), jack_port_name(port));
  if (r != 0 && r != EEXIST) throw InputError("cannot connect JACK MIDI port " + src + " to " + jack_port_name(port));
}

void MidiClockSource::stop() {
  if (!client_) return;
  gate_.close();
  if (active_) jack_deactivate(client_);
  jack_client_close(client_);
  client_ = nullptr;
}

int MidiClockSource::on_process(unsigned nframes, void* arg) {
  auto* self = static_cast<MidiClockSource*>(arg);
  if (!self->gate_.enter()) return 0;
  self->process(nframes);
  self->gate_.leave();
  return 0;
}

void MidiClockSource::process(unsigned nframes) {
  jack_port_t* port = port_.load(std::memory_order_acquire);
  if (!port) return;
  const jack_nframes_t cycle = jack_last_frame_time(client_);
  void* buf = jack_port_get_buffer(port, nframes);
  const std::uint32_t n = jack_midi_get_event_count(buf);
  bool changed = false;
  for (std::uint32_t i = 0; i < n; ++i) {
    jack_midi_event_t ev;
    if (jack_midi_event_get(&ev, buf, i) != 0) continue;
    // An event at offset x came in with the audio input's sample x of this cycle: the engine counts that
    // sample as frame cycle + x (from its first cycle's frame), and it was captured a period before.
    const jack_nframes_t frame = cycle + ev.time;
    const std::int64_t us = jack_time_on_raw_clock(jack_frames_to_time(client_, frame - nframes));
    changed |= follower_.message(ev.buffer, ev.size, us, frame);
  }
  changed |= follower_.idle(jack_time_on_raw_clock(jack_frames_to_time(client_, cycle)));
  if (changed) cell_.write(follower_.grid()), clocks_.store(follower_.clocks(), std::memory_order_relaxed);
}

}  // namespace d2m
