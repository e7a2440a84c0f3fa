// d2m latency: measures a rig and the engine on it. Plays a click track out of JACK or a PortAudio
// device, listens to it coming back (a loopback cable, or JACK's own connection with --software-loop),
// and runs the live engine on what comes back: the rig's round trip, and d2m's detection, prediction and
// engine figures.
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <ostream>
#include <thread>

#include "commands.hpp"
#include "stage_commands.hpp"
#include "offline/latency/click_track.hpp"
#include "offline/latency/latency_analysis.hpp"
#include "offline/latency/latency_report.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/audio/jack_duplex.hpp"
#include "rt/audio/portaudio_duplex.hpp"
#include "rt/core/atomic_file.hpp"
#include "rt/core/memory_lock.hpp"
#include "rt/live/live_engine.hpp"

namespace d2m::cli {
namespace {

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

struct Options {
  bool jack = false, software_loop = false;
  std::string out, in, device, report, plot, motions, clicks, client = "d2m-latency";
  double duration = 30, display_ms = 0, max_round_trip_ms = 500, rate = 0;
  int period = 256;
};

// What is measured: a JACK client or a PortAudio device, each playing and hearing in one callback.
class Rig {
 public:
  virtual ~Rig() = default;
  virtual double rate() const = 0;
  virtual int period() const = 0;
  virtual void start(DuplexCallback cb) = 0;
  virtual void stop() = 0;
  virtual bool alive() const = 0;
  virtual std::string lost_input() const { return {}; }  // why the input no longer hears the loop, or ""
  virtual int capture_latency() const = 0;
  virtual int playback_latency() const = 0;
  virtual std::uint64_t xruns() const = 0;
  virtual std::string input_name() const = 0;
  virtual std::string lost_what() const = 0;  // "the JACK server", "the audio device ..."
};

class JackRig : public Rig {
 public:
  explicit JackRig(const Options& o) : o_(o), jack_(o.client) { jack_.check_ports(o.out, o.in); }
  double rate() const override { return jack_.sample_rate(); }
  int period() const override { return jack_.period_frames(); }
  void start(DuplexCallback cb) override { jack_.start(std::move(cb), o_.out, o_.in, o_.software_loop); }
  void stop() override { jack_.stop(); }
  bool alive() const override { return jack_.alive(); }
  std::string lost_input() const override {
    return !o_.software_loop && !jack_.input_connected() ? "the input " + o_.in + " is no longer connected (its port vanished?)" : "";
  }
  int capture_latency() const override { return jack_.capture_latency_frames(); }
  int playback_latency() const override { return jack_.playback_latency_frames(); }
  std::uint64_t xruns() const override { return jack_.xruns(); }
  std::string input_name() const override { return o_.software_loop ? "the software loop" : o_.in; }
  std::string lost_what() const override { return "the JACK server"; }

 private:
  const Options& o_;
  JackDuplex jack_;
};

class PortAudioRig : public Rig {
 public:
  explicit PortAudioRig(const Options& o) : pa_(o.device, o.rate, o.period) {}
  double rate() const override { return pa_.sample_rate(); }
  int period() const override { return pa_.period_frames(); }
  void start(DuplexCallback cb) override { pa_.start(std::move(cb)); }
  void stop() override { pa_.stop(); }
  bool alive() const override { return pa_.alive(); }
  int capture_latency() const override { return pa_.capture_latency_frames(); }
  int playback_latency() const override { return pa_.playback_latency_frames(); }
  std::uint64_t xruns() const override { return pa_.xruns(); }
  std::string input_name() const override { return "the input of " + pa_.name(); }
  std::string lost_what() const override { return "the audio device " + pa_.name(); }

 private:
  PortAudioDuplex pa_;
};

// Written by the audio callback into storage sized before it starts, read by the others.
struct Capture {
  std::vector<float> heard;
  std::vector<float> callback_pct;
  std::vector<std::int64_t> period_end_frame, period_end_ns;
  std::atomic<size_t> frames{0}, periods{0};
};

void run_latency(const Options& o) {
  if (o.jack == !o.device.empty()) throw InputError("d2m latency needs one of --jack (a JACK server) or --device NAME (a PortAudio device; see d2m devices)");
  if (o.jack && !o.software_loop && o.in.empty())
    throw InputError("nothing to listen to: give --in PORT (the capture port your loopback cable comes back on) or --software-loop");
  if (!o.jack && (o.software_loop || !o.in.empty() || !o.out.empty()))
    throw InputError("--in, --out and --software-loop are JACK's; with --device the loopback cable goes from the device's first output to its first input");
  // A missing port or device is said before the motion library is loaded.
  const std::unique_ptr<Rig> rig = o.jack ? std::unique_ptr<Rig>(std::make_unique<JackRig>(o)) : std::make_unique<PortAudioRig>(o);
  const MotionDatabase db = open_motion_library(o.motions.empty() ? "builtin" : o.motions);
  const double rate = rig->rate();
  const ClickTrack track = make_click_track(rate, o.duration);
  if (!o.clicks.empty()) write_click_track(track, o.clicks);
  const double tail_s = o.max_round_trip_ms / 1000.0 + 0.5;  // the last clicks still coming back
  const size_t total = track.samples.size() + static_cast<size_t>(tail_s * rate);

  Capture cap;
  cap.heard.assign(total, 0.0f);
  const size_t max_periods = total / 16 + 16;  // JACK's smallest period is 16 frames
  cap.callback_pct.assign(max_periods, 0.0f);
  cap.period_end_frame.assign(max_periods, 0);
  cap.period_end_ns.assign(max_periods, 0);

  LiveEngineConfig cfg;
  cfg.input_rate = rate;
  cfg.max_period = std::max(4096, rig->period());
  cfg.verbose = false;
  LiveEngine engine(db, cfg);
  std::vector<BeatRecord> beats;
  beats.reserve(track.clicks.size() * 2 + 64);
  engine.set_listener([&](const MusicEvent& e) {
    if (e.kind != MusicEvent::Kind::Beat || beats.size() == beats.capacity()) return;
    // The period that emitted it: the first whose end is at or after its frame.
    const size_t n = cap.periods.load(std::memory_order_acquire);
    const auto end = cap.period_end_frame.begin() + static_cast<std::ptrdiff_t>(n);
    const auto it = std::lower_bound(cap.period_end_frame.begin(), end, e.frame);
    const double engine_ms = it == end ? 0.0 : (now_ns() - cap.period_end_ns[static_cast<size_t>(it - cap.period_end_frame.begin())]) / 1e6;
    beats.push_back({e.frame, e.time_s, engine_ms});
  });
  const MemoryLock memory = lock_process_memory();  // what d2m live does before its source starts
  engine.start();

  size_t played = 0;  // audio thread only
  rig->start(
      [&](const float* in, float* out, int frames) {
        const std::int64_t t0 = now_ns();
        const auto n = static_cast<size_t>(frames);
        for (size_t i = 0; i < n; ++i) out[i] = played + i < track.samples.size() ? track.samples[played + i] : 0.0f;
        played += n;
        const size_t at = cap.frames.load(std::memory_order_relaxed);
        if (at < total) std::memcpy(&cap.heard[at], in, std::min(n, total - at) * sizeof(float));
        engine.audio(&in, 1, frames);
        const size_t p = cap.periods.load(std::memory_order_relaxed);
        if (p < max_periods) {
          const std::int64_t t1 = now_ns();
          cap.callback_pct[p] = static_cast<float>((t1 - t0) / 1e9 / (frames / rate) * 100.0);
          cap.period_end_frame[p] = static_cast<std::int64_t>(at + n);
          cap.period_end_ns[p] = t1;
          cap.periods.store(p + 1, std::memory_order_release);
        }
        cap.frames.store(std::min(total, at + n), std::memory_order_release);
      });
  // Whatever ends this function (an error thrown below included), the JACK callback and the engine
  // thread stop before the buffers, the engine and the beat list they write to are destroyed.
  struct StopFirst {
    Rig& rig;
    LiveEngine& engine;
    ~StopFirst() {
      rig.stop();
      engine.stop();
    }
  } stop_first{*rig, engine};

  // Watch: the server, the input's connection, and whether the clicks come back at all.
  const auto started = std::chrono::steady_clock::now();
  bool heard_something = false;
  const double silence_check_s = 0.5 + 1.0 + o.max_round_trip_ms / 1000.0;  // the first click, a beat on, back
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const size_t f = cap.frames.load(std::memory_order_acquire);
    if (f >= total) break;
    if (!rig->alive()) throw InputError(rig->lost_what() + " went away after " + num(f / rate) + " s of the measurement; nothing was written");
    if (const std::string lost = rig->lost_input(); !lost.empty())
      throw InputError(lost + " after " + num(f / rate) + " s; nothing was written");
    if (!heard_something) {
      float peak = 0;
      for (size_t i = 0; i < f; ++i) peak = std::max(peak, std::abs(cap.heard[i]));
      heard_something = peak > 1e-3f;  // -60 dBFS
      if (!heard_something && f / rate > std::min(silence_check_s, o.duration))
        throw InputError("nothing came back on " + rig->input_name() + " within " +
                         num(f / rate) + " s (silence below -60 dBFS): is the loopback connected? nothing was written");
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (wall > 2.0 * (o.duration + tail_s) + 5.0)
      throw InputError("JACK ran far slower than real time (" + num(f / rate) + " s of audio in " + num(wall) + " s); nothing was written");
  }
  engine.stop();
  const std::uint64_t xruns = rig->xruns();
  const int capture = rig->capture_latency(), playback = rig->playback_latency();
  const int period = rig->period();
  rig->stop();

  LatencyResult r;
  r.sample_rate = rate;
  r.duration_s = o.duration;
  r.display_ms = o.display_ms;
  r.period_frames = period;
  r.software_loop = o.software_loop;
  r.round_trip = measure_round_trip(track, cap.heard, static_cast<int>(o.max_round_trip_ms / 1000.0 * rate));
  if (!r.round_trip.found)
    throw InputError("the clicks did not come back within " + num(o.max_round_trip_ms) + " ms (something else is on the input?); nothing was written");
  r.capture_latency_frames = capture;
  r.playback_latency_frames = playback;
  r.beats = match_beats(track, r.round_trip.frames, beats);
  r.callback_pct.assign(cap.callback_pct.begin(), cap.callback_pct.begin() + static_cast<std::ptrdiff_t>(cap.periods.load()));
  r.xruns = xruns;
  r.memory_locked = memory.locked;
  const LiveAnalyzer& an = engine.analyzer();
  r.stages = {{"resampler", "beats", an.resampler_delay_s() * 1000.0},
              {"onsets", "beats", an.onset_latency_s() * 1000.0},
              {"tracker", "beats", -an.tracker_mean_lead_s() * 1000.0},
              // Events leave with the period they were found in: on average half a period after their hop.
              {"callback", "beats", 0.5 * period / rate * 1000.0},
              {"constant-Q", "intensity", an.intensity_latency_s() * 1000.0}};
  std::fputs(latency_table(r).c_str(), stdout);
  if (!o.report.empty()) {
    const std::string j = latency_json(r).dump(2);
    write_file_atomically(o.report, [&](std::ostream& s) { s << j << '\n'; });
  }
  if (!o.plot.empty()) plot_latency(r, o.plot);
}

}  // namespace

void add_latency(CLI::App& app) {
  auto* cmd = app.add_subcommand("latency", stage_about("latency"));
  static Options o;
  cmd->add_flag("--jack", o.jack, "Measure through JACK (the server must be running)");
  cmd->add_option("--device", o.device, "Or measure a PortAudio device (index or name, see d2m devices): a loopback cable from its first output to its first input");
  cmd->add_option("--rate", o.rate, "With --device: sample rate (default: the device's)")->check(finite_range(8000, 384000));
  cmd->add_option("--period", o.period, "With --device: frames per callback")->check(CLI::Range(16, 8192))->capture_default_str();
  cmd->add_option("--out", o.out, "Play the clicks to this port (\"system\": the first playback port)");
  cmd->add_option("--in", o.in, "Listen on this port (\"system\": the first capture port), where the loopback comes back");
  cmd->add_flag("--software-loop", o.software_loop, "Connect the clicks straight back in, inside JACK (no hardware)");
  cmd->add_option("--duration", o.duration, "Seconds of clicks (three tempi)")->check(finite_range(5, 600))->capture_default_str();
  cmd->add_option("--display-ms", o.display_ms, "Your projector's or screen's delay, for the --output-latency advice")
      ->check(finite_range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--max-round-trip-ms", o.max_round_trip_ms, "Longest round trip looked for")->check(finite_range(1, 2000))->capture_default_str();
  cmd->add_option("--motions", o.motions, "Motion library for the engine (default: the built-in dancer)");
  cmd->add_option("--report", o.report, "Write the figures as JSON");
  cmd->add_option("--plot", o.plot, "Write histograms of the beat errors and the callback's load as PNG");
  cmd->add_option("--write-clicks", o.clicks, "Also write the click track as WAV (and its .beats)");
  cmd->add_option("--client-name", o.client, "The JACK client name")->capture_default_str();
  cmd->callback([] { run_latency(o); });
}

}  // namespace d2m::cli
