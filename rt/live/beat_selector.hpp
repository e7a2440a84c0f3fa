#pragma once
// Which beat the dancer follows, on the engine's thread: the audio tracker's, or a grid from the booth
// (rt/live/beat_source: Ableton Link, MIDI clock, taps), by the user's choice (--beat-source, OSC
// PREFIX/source) or, in auto, a Link session or a clock that is there and playing, then taps, else the
// audio. Everything downstream (planner, event log, OSC, VMC, Link out) sees the beat events this emits,
// whatever their source.
//
// - A grid's beats are emitted lead_s before their time (external sources know the future).
// - Switching keeps the dancer's phase continuous: no beat event comes closer than half a period to
//   the one before it, so a switch never doubles a beat.
// - The audio tracker runs on as a check: each of its beats is compared with the grid followed (same
//   tempo within 4 %, within a fifth of a period), so the status can say whether the audio agrees.
// - With the audio source, a change of the emitted schedule's phase needs sustained evidence: tracker
//   beats off the schedule (more than a quarter period) are held back, the schedule carries on on its
//   own, and only phase_change_beats of them in a row move it (as a change of tempo level needs
//   sustained evidence in the tracker). A tracker that slips to the off-beat for a few beats (a gap in
//   the input, a fill) leaves the dancer on the beat.
// - Tempi outside [min_bpm, max_bpm] from a grid are refused with one log line; the source in use is
//   kept (a refused grid of the source in use is carried on from its last good one).
//
// No allocation after construction; it never blocks (the tap source's lock is only taken on a choice).
#include <atomic>
#include <cmath>
#include <vector>
#include <cstdint>
#include <functional>
#include <string>

#include "beat_source.hpp"
#include "event_queue.hpp"

namespace d2m {

class TapSource;

struct BeatSelectorConfig {
  BeatSourceKind mode = BeatSourceKind::Auto;
  double min_bpm = 30, max_bpm = 300;
  double lead_s = 0.05;
  double phase_change_beats = 4;
  bool verbose = true;
};

// The engine's audio clock against the engine's clock (rt/core/raw_clock.hpp): engine seconds =
// raw_us / 1e6 - offset. The offset is the least (capture time - audio time) over the last 0.2 s of
// callbacks: a callback can be late, never early, so the least is the truest (as the Link output maps).
class AudioClockMap {
 public:
  AudioClockMap() : recent_(256) {}
  void callback(std::int64_t frames, std::int64_t raw_us, double rate);
  bool valid() const { return valid_; }
  double audio_s(std::int64_t raw_us) const { return static_cast<double>(raw_us) / 1e6 - offset_s_; }
  std::int64_t raw_us(double audio_s) const { return static_cast<std::int64_t>(std::llround((audio_s + offset_s_) * 1e6)); }

 private:
  std::vector<std::pair<double, double>> recent_;
  size_t at_ = 0;
  std::int64_t last_frames_ = -1;
  double offset_s_ = 0;
  bool valid_ = false;
};

struct BeatStatus {
  BeatSourceKind active = BeatSourceKind::Audio, mode = BeatSourceKind::Auto;
  double bpm = 0;
  int audio_agrees = -1;    // with an external source: 1 agrees, 0 disagrees, -1 no audio beat lately
  double audio_bpm = 0;
  int fell_back_from = -1;  // the source the audio stands in for (its kind), -1 none
  bool fell_back_present = false;  // that source is there but stopped (else gone)
};
// "link 128.0 bpm · audio agrees", "midi-clock stopped → audio 143.2 bpm", "audio 120.0 bpm".
std::string beat_status_text(const BeatStatus& s);

class BeatSelector {
 public:
  using Emit = std::function<void(const MusicEvent&)>;
  // Any source may be null (not configured); all must outlive this.
  BeatSelector(const BeatSelectorConfig& config, BeatSource* link, BeatSource* clock, TapSource* tap, BeatControl* control, Emit emit);

  // A beat from the audio tracker, in engine seconds; `frame` is the audio frame it came at.
  void on_audio_beat(const MusicEvent& e, double now);
  // Every pass of the engine's thread: engine time `now`, the clock map, and the engine's holdover
  // (engine seconds = audio seconds + holdover).
  // `jack_origin`: the JACK frame of the engine's audio frame 0 when its input is JACK (else 0).
  void update(double now, const AudioClockMap& map, double holdover, std::int64_t frame, std::int64_t jack_origin = 0);
  BeatStatus status() const;
  BeatSourceKind active() const { return static_cast<BeatSourceKind>(active_.load(std::memory_order_relaxed)); }

 private:
  bool usable(int k, BeatGrid& g, bool auto_mode);
  void choose(double now);
  void emit_beat(double t, double bpm, int beat_in_bar_raw, int meter, float confidence, std::int64_t frame);
  void emit_external(const BeatGrid& g, double now, const AudioClockMap& map, double holdover, std::int64_t frame, std::int64_t jack_origin);

  BeatSelectorConfig cfg_;
  BeatSource* src_[kBeatSourceKinds] = {};
  TapSource* tap_;
  BeatControl* control_;
  Emit emit_;
  BeatSourceKind mode_;
  std::atomic<int> active_{0}, agrees_{-1}, fell_from_{-1};
  std::atomic<bool> fell_present_{false};
  std::atomic<double> bpm_{0}, audio_bpm_{0};
  std::atomic<int> mode_out_{static_cast<int>(BeatSourceKind::Auto)};
  BeatGrid good_[kBeatSourceKinds];  // the last grid of each source that was in range
  bool refused_[kBeatSourceKinds] = {};
  // The emitted schedule.
  double last_t_ = -1e300, period_ = 0.5, nudge_s_ = 0;
  int last_bib_ = 0, meter_ = 4, bar_offset_ = 0;
  std::int32_t bar_ = 0;
  // The audio source's schedule: its anchor, held off-schedule tracker beats.
  double anchor_t_ = -1e300;
  int off_ = 0;
  bool holding_ = false;
  double last_audio_t_ = -1e300;
  double agree_score_ = 0.5;
  double last_now_ = 0;
  // Engine seconds of the latest grid (for the audio check), when an external source is followed.
  double ext_t_ref_ = 0, ext_beat_ = 0, ext_bpm_ = 0;
  bool have_ext_ = false;
};

}  // namespace d2m
