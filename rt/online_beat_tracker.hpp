#pragma once
// The causal beat tracker of the audio callback: per hop, the complex spectral difference (the onset
// evidence the offline tracker uses too; see rt/complex_onset.hpp) at the full input rate, the sliding
// constant-Q transform on the signal halved (for live intensity), a forward dynamic-programming score
// over a ring of recent onsets, and the tempo from their autocorrelation every half second. It predicts the next beat and commits to it before it
// happens. Everything is allocated at construction; process() allocates nothing, takes no lock, makes
// no system call, and does a bounded amount of work.
#include <cstdint>
#include <vector>

#include "complex_onset.hpp"
#include "constant_q.hpp"
#include "event_queue.hpp"
#include "halfband.hpp"
#include "onset.hpp"

namespace d2m {

struct OnlineBeatConfig {
  double sample_rate = 44100.0;  // input rate; the constant-Q transform runs at half of it
  int hop = 512;                 // input samples per hop (11.6 ms)
  double min_bpm = 50, max_bpm = 220;
  double prior_bpm = 140, prior_octaves = 1.0;  // as offline (offline/beat_tracker.hpp)
  double window_s = 8.0;       // onset history used for tempo and phase
  double tempo_every_s = 0.5;  // how often the tempo is re-estimated
  double tightness = 60.0;     // DP penalty per squared log-interval deviation
  // Memory of the running mean and spread the onsets are measured against, and the cost of a tempo
  // change per octave (log-likelihood). Measured on the reference clips (online F): 0.5 s and 2.0 gave
  // 0.606, 1 s and 0.75 give 0.691; 0.5-1.0 per octave is a plateau, 0 lets the tempo wander (0.659).
  double mean_memory_s = 1.0;
  double tempo_change_penalty = 0.75;
  // Swing check, as offline (offline/beat_tracker.cpp, swing_phase_check): when the onsets a third of
  // the way between the tracker's beats outweigh those at a half and at two thirds by this ratio, the
  // tracker is on the swung off-beats and its beats move a third of a period later. 0 turns it off.
  // Weighed afresh at every hop over the latest swing_periods periods, so it is noisier than offline's
  // whole-song figure and needs a higher ratio (online F: ratio 2 0.790, 3 0.799, 4 0.785; without the
  // check 0.694 before the low-band check existed).
  double swing_ratio = 3.0;
  int swing_periods = 12;
  // Low-band phase check, as offline (offline/beat_tracker.cpp, low_phase_check): when kick and bass
  // onsets (C2-B2) halfway between the tracker's beats outweigh those on them by this ratio, the beats
  // move half a period. Weighed like the swing check, so again noisier than offline: online F with the
  // ratio at 1.5 0.786, 2 0.799, 2.5 0.793, 3 0.778; without the check 0.753. 0 turns it off.
  double low_ratio = 2.0;
  // Weights of the autocorrelation at twice and three times a tempo's lag, as offline (w2 0.5: online F
  // 0.686, 1.0: 0.692; w3 0: 0.749, 0.25-0.33: 0.753, 0.4: 0.750, with the swing check).
  double w2 = 1.0;
  double w3 = 0.33;
};

class OnlineBeatTracker {
 public:
  explicit OnlineBeatTracker(const OnlineBeatConfig& config = {});

  // One hop of `hop` samples at sample_rate. Returns true and fills `beat` when a beat is committed in
  // this hop: beat->time_s is the predicted beat time (not earlier than the end of this hop minus a hop).
  bool process(const float* hop_samples, MusicEvent* beat);
  // From the newest sample to the time the newest onset value describes.
  int latency_samples() const;
  double bpm() const;
  std::int64_t samples_seen() const { return samples_; }
  // The constant-Q magnitudes of the latest hop (onset_cq_config() at half the input rate: semitones from
  // C2), for live intensity.
  const float* magnitudes() const { return mags_.data(); }
  int bins() const { return cq_.bins(); }

 private:
  void estimate_tempo();
  void check_phase(double grid_beat_s, double period_s, double now_s);  // the swing and low-band checks, every hop
  double evidence_near(double t) const;  // the strongest onset within two frames of time t
  double low_evidence_near(double t) const;  // the same for the low band's onsets
  double onset_time(std::int64_t frame) const;  // seconds of onset frame index

  OnlineBeatConfig cfg_;
  ComplexOnset csd_;
  HalfbandDecimator half_;
  ConstantQ cq_;
  LowBandOnset low_band_;
  std::vector<float> half_hop_, mags_;
  int ring_ = 0;                           // frames in the history rings
  std::vector<double> onset_, score_;      // normalised onset and DP score, per frame, ring
  std::vector<double> ac_;                 // autocorrelation scratch
  std::int64_t frame_ = -1;                // index of the newest onset frame
  std::int64_t samples_ = 0;
  double mean_ = 0, var_ = 1;              // running statistics of D for normalisation
  double period_ = 0;                      // frames
  int since_tempo_ = 0, tempo_every_ = 0;
  static constexpr int kTempoSlices = 16;
  int ac_lag_ = -1, ac_have_ = 0, ac_lmin_ = 0, ac_lmax_ = 0;  // the autocorrelation in progress
  double next_beat_s_ = -1, last_emitted_s_ = -1e9;
  int disagree_ = 0;  // beats in a row whose prediction disagreed with the schedule
  double prev_grid_s_ = -1e9;  // the grid's beat at the previous check
  double phase_shift_ = 0;  // the phase checks' shift of the beats: 0, 1/3 (swing) or 1/2 (low band), of a period
  // The low band's onsets per constant-Q hop (ring, as onset_) and their statistics.
  std::vector<double> low_;
  std::int64_t low_push_ = -1;
  double low_mean_ = 0, low_var_ = 1;
};

}  // namespace d2m
