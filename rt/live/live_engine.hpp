#pragma once
// The live engine: the audio callback's analyzer, the event queue, the look-ahead planner and the 100 Hz
// pose clock, wired together. Any audio source (JACK, PortAudio, a file) calls audio() from its callback;
// the engine's own thread drains the events, keeps the plan ahead, and publishes poses on the PoseBus.
//
// Clock: poses are stamped in audio time (frames the callback has seen, divided by the rate), never the
// wall clock; between callbacks the engine thread interpolates, so publication is smooth. The pose for
// audio time t is published when the audio clock reaches t - output_latency: a projector's delay is
// paid in advance and accents are seen on the beat.
//
// Holdover: when the callback stops (the JACK server died, a device vanished) the clock carries on from
// the wall clock, the dancer continues on the last tempo and then eases to idle; when audio returns the
// clock follows it again.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "beat_selector.hpp"
#include "rt/output/bvh_recorder.hpp"
#include "energy_sections.hpp"
#include "rt/output/event_log.hpp"
#include "rt/motion/foot_planter.hpp"
#include "live_analyzer.hpp"
#include "rt/motion/motion_db.hpp"
#include "planner.hpp"
#include "pose_bus.hpp"

namespace d2m {

struct LiveEngineConfig {
  double input_rate = 48000.0;
  int max_period = 4096;
  double output_latency_s = 0.0;
  double pose_hz = 100.0;
  bool freewheel = false;     // the source runs as fast as it can and waits for the engine between periods
  double stall_s = 0.25;      // no audio for this long: holdover on the wall clock
  PlannerConfig planner;
  double min_bpm = BarPointerConfig{}.min_bpm, max_bpm = BarPointerConfig{}.max_bpm;  // the tempi the tracker considers
  bool foot_lock = true;      // pin planted feet (rt/motion/foot_planter); --no-foot-lock to compare
  std::string events_path;    // --events JSONL, empty for none
  std::string record_path;    // --record BVH, empty for none
  // Poses at or after this time are not recorded (0: no end): --duration's end, so that the recording
  // lasts exactly as long however late the caller notices that the time is up.
  double record_until_s = 0;
  bool verbose = true;        // state changes on stderr
  // The beat followed (rt/live/beat_selector): the sources configured (null: not there; they must
  // outlive the engine) and the user's requests.
  BeatSelectorConfig beat;
  BeatSource* link_source = nullptr;
  BeatSource* clock_source = nullptr;
  TapSource* tap_source = nullptr;
  BeatControl* beat_control = nullptr;
};

struct LiveStats {
  std::uint64_t beats = 0, keyframes = 0, locked_keyframes = 0, poses = 0, dropped_events = 0, replans = 0;
  std::uint64_t dropped_writes = 0;  // event-log lines and recorded frames a slow disk made us drop
  double min_planned_ahead_s = 1e9;  // the least look-ahead seen when a pose was published
  double bpm = 0;
  double planned_ahead_s = 0;  // now
  double planner_mean_us = 0, planner_max_us = 0;  // time per planner update on the engine thread
  bool holdover = false;
  std::uint64_t holdovers = 0;
  // The input level the silence gate sees (dBFS, the loudest hop of the last 1.5 s) and whether it is
  // below the gate (no beats are reported, the dancer waits); -120 and quiet before any audio.
  double input_dbfs = -120;
  bool input_quiet = true;
};

class LiveEngine {
 public:
  LiveEngine(const MotionDatabase& db, const LiveEngineConfig& config);
  ~LiveEngine();
  LiveEngine(const LiveEngine&) = delete;
  LiveEngine& operator=(const LiveEngine&) = delete;

  // Audio thread: one period. No allocation, no lock, no system call. `capture_us` as the source gives it
  // (AudioCallback); 0: the period is taken to have arrived now.
  void audio(const float* const* channels, int channel_count, int frames, std::int64_t capture_us = 0);
  // The audio source's label for the log (e.g. JACK frame time of the first callback).
  void set_frame_origin(std::int64_t origin) { frame_origin_.store(origin, std::memory_order_relaxed); }

  // Called on the engine thread for every event as it is handled (times in engine seconds), section
  // changes included (kind Segment). Set before start(); it must not block (network outputs queue).
  using Listener = std::function<void(const MusicEvent&)>;
  void set_listener(Listener l) { listener_ = std::move(l); }

  void start();
  // Stops the engine thread and writes the event log and the recording.
  void stop();
  // Freewheel sources call this between periods: returns when the engine has handled all audio so far.
  void wait_caught_up() const;

  const PoseBus& poses() const { return *bus_; }
  LiveStats stats() const;
  int latency_samples() const { return analyzer_.latency_samples(); }
  const LiveAnalyzer& analyzer() const { return analyzer_; }  // its declared latencies
  // Which beat the dancer follows, and whether the audio agrees (any thread).
  BeatStatus beat_status() const { return selector_.status(); }
  // The audio clock against the engine's clock (rt/core/raw_clock.hpp) as of the last callback: input frames seen by then, and
  // when the newest of them was captured (the source's time, or the callback's) in microseconds. False
  // before the first callback. For outputs that map beats to another clock (Link).
  bool last_callback(std::int64_t& frames, std::int64_t& raw_us) const;
  double audio_time() const;

 private:
  void run();
  void handle_events(double holdover, double now);
  void on_beat_event(const MusicEvent& e);
  void publish(double t);

  const MotionDatabase& db_;
  LiveEngineConfig cfg_;
  LiveEventQueue queue_;
  LiveAnalyzer analyzer_;
  Planner planner_;
  FootPlanter feet_;
  std::unique_ptr<PoseBus> bus_;
  std::unique_ptr<EventLog> log_;
  std::unique_ptr<BvhRecorder> recorder_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::int64_t> frames_{0}, handled_frames_{-1}, frame_origin_{0};
  std::atomic<std::uint32_t> cb_seq_{0};  // seqlock over the two below: odd while they are written
  std::atomic<std::int64_t> cb_frames_{0}, cb_us_{0};
  // Engine-thread state.
  Pose pose_;
  std::vector<float> packed_;
  std::vector<ShownKeyframe> shown_;
  std::uint64_t next_tick_ = 0;
  double holdover_s_ = 0;
  std::vector<double> upcoming_beats_;
  EnergySections sections_;
  Listener listener_;
  AudioClockMap clock_map_;
  BeatSelector selector_;
  mutable std::atomic<std::uint64_t> beats_{0}, keyframes_{0}, locked_keyframes_{0}, poses_{0}, replans_{0}, holdovers_{0};
  std::atomic<double> min_ahead_{1e9}, bpm_{0}, ahead_{0}, plan_sum_us_{0}, plan_max_us_{0};
  std::atomic<std::uint64_t> plan_n_{0};
  std::atomic<bool> in_holdover_{false};
};

}  // namespace d2m
