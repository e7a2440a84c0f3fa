#pragma once
// Everything the audio callback does, in one object: mix the period's channels to mono, resample to the
// tracker's rate (libsamplerate, when the device rate differs), run the causal beat tracker hop by hop,
// measure live intensity, and push beat, downbeat, tempo and intensity events to the lock-free queue. A
// pause (1.5 s below silence_dbfs) ends a song, and the tracker starts afresh on the sound that ends
// the quiet: what it heard of the silence (dither, hum) says nothing of the song to come.
//
// A gap (frames the source's clock went on without us: a JACK cycle this process missed) is time that
// passed, not silence: the tracker hears it filled with the input of a whole number of beats before (at
// its tempo), so that its phase and tempo carry on through the gap instead of hearing a drop-out and
// then a false onset where the sound comes back.
//
// Everything is allocated at construction. process() allocates nothing, takes no lock, makes no system
// call, and its work per period is bounded by the period's length (longer periods than max_period
// are taken max_period frames at a time).
#include <atomic>
#include <cstdint>
#include <vector>

#include "event_queue.hpp"
#include "rt/beat/online_bar_tracker.hpp"

typedef struct SRC_STATE_tag SRC_STATE;

namespace d2m {

using LiveEventQueue = EventQueue<4096>;

struct LiveAnalyzerConfig {
  double input_rate = 48000.0;
  int max_period = 4096;           // frames taken at a time; a longer period is split, never cut
  double silence_dbfs = -55.0;     // below this (the loudest hop of the last 1.5 s), beats are not reported: nobody dances to silence
  double intensity_every_s = 0.1;
  double tempo_every_s = 1.0;
  OnlineBarConfig tracker;         // its sample_rate is the analysis rate (44.1 kHz by default)
};

class LiveAnalyzer {
 public:
  // The model must outlive the analyzer.
  LiveAnalyzer(const LiveAnalyzerConfig& config, LiveEventQueue& out, const RhythmModel& model = RhythmModel::builtin());
  ~LiveAnalyzer();
  LiveAnalyzer(const LiveAnalyzer&) = delete;
  LiveAnalyzer& operator=(const LiveAnalyzer&) = delete;

  static constexpr int kMaxChannels = 64;  // more are ignored
  // One period of `frames` frames, any length; channels[c][i]. Event frames and times are in input
  // frames and seconds since the first process() call.
  void process(const float* const* channels, int channel_count, int frames);
  // `frames` frames the source missed (see above); as bounded as process().
  void gap(int frames);
  std::int64_t gap_frames() const { return gap_frames_; }
  // Input samples from a sound entering to the event that reports it, at the input rate: the resampler's
  // delay plus the tracker's. (A beat is *predicted*, so beat events come before the beat itself.)
  int latency_samples() const;
  // The same, stage by stage, in seconds. The tracker predicts over its onsets' latency and commits a
  // beat up to one hop before it happens: its share is minus the onsets' latency and minus its lead
  // (which it measures: mean_lead_s), so a beat event is emitted about resampler_delay_s() - that lead
  // after its beat, plus the wait for the end of the period it was found in.
  double resampler_delay_s() const { return resampler_delay_s_; }
  double onset_latency_s() const { return tracker_.latency_samples() / cfg_.tracker.sample_rate; }
  double tracker_mean_lead_s() const { return onset_latency_s() + tracker_.mean_lead_s(); }
  // Intensity events: the constant-Q transform's window, half of it in the past.
  double intensity_latency_s() const { return tracker_.intensity_latency_samples() / cfg_.tracker.sample_rate + resampler_delay_s_; }
  std::int64_t frames_seen() const { return frames_; }
  double input_rate() const { return cfg_.input_rate; }
  double bpm() const { return tracker_.bpm(); }
  // The input level as the silence gate sees it (the loudest hop of the last 1.5 s, dBFS), and the gate:
  // read from any thread, so that a user can see why the dancer waits.
  double level_dbfs() const { return level_db_.load(std::memory_order_relaxed); }
  double silence_dbfs() const { return cfg_.silence_dbfs; }
  const OnlineBarTracker& tracker() const { return tracker_; }

 private:
  void process_chunk(const float* const* channels, int channel_count, int frames);
  void consume_mono(int frames);
  void run_hop();

  LiveAnalyzerConfig cfg_;
  LiveEventQueue& out_;
  OnlineBarTracker tracker_;
  bool quiet_ = false;  // the input has been below silence_dbfs long enough to reset the tracker
  SRC_STATE* src_ = nullptr;
  double ratio_ = 1.0;
  double resampler_delay_s_ = 0;
  std::vector<float> mono_, resampled_, hop_;
  std::vector<float> history_;  // the last few seconds of mono input, a ring (for gaps)
  size_t history_at_ = 0;
  std::int64_t gap_frames_ = 0;
  size_t hop_fill_ = 0;
  std::int64_t frames_ = 0;
  std::vector<double> hop_power_;  // mean square per hop, ring
  size_t hop_power_at_ = 0;
  std::atomic<float> level_db_{-120.0f};
  double intensity_ = 0;   // smoothed C4-C6 constant-Q level
  int hops_to_intensity_ = 0, intensity_every_ = 1;
  int hops_to_tempo_ = 0, tempo_every_ = 1;
  int c4_ = 24, c6_ = 48;
};

}  // namespace d2m
