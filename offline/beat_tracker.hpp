#pragma once
// Offline beats (paper section 3.2, extended for tempo changes): the onset component D(t) of the whole
// song; tempo from windowed autocorrelation of D, with the tempo octave chosen by a prior and a smooth
// tempo path (Viterbi over windows); beat phase by dynamic programming against D, which is the
// pulse-train cross-correlation of the paper made local, so that drift never accumulates.
#include <functional>
#include <string>
#include <vector>

#include "rt/constant_q.hpp"

namespace d2m {

struct OnsetCurve {
  double frame_rate = 0;     // frames per second
  double time_offset = 0;    // seconds of frame 0's onset
  std::vector<float> d;      // D(t)
  std::vector<float> csd;    // the complex spectral difference (rt/complex_onset), on D's frame times
  std::vector<float> low;    // log-magnitude flux of the constant-Q bins below kLowOnsetHz (rt/onset.hpp: kick, bass), on D's frame times
  double rms = 0;            // of the whole signal, to tell silence from music
  double duration_s = 0;
};

// The CQT used for beats: rt's onset_cq_config() (C2-C8, short windows, 22.05 kHz, 256-sample hops).
ConstantQConfig beat_cq_config();

// Streams the file (read at twice the CQT's rate, 44.1 kHz) through the constant-Q transform and the
// onset detector (on the signal halved to 22.05 kHz) and the complex spectral difference (at full rate:
// hi-hats and cymbals above 11 kHz carry the beat's phase in much music).
OnsetCurve onset_curve_of_file(const std::string& path, const ConstantQConfig& cq = beat_cq_config());
// From any source of samples at `input_rate` (cq.sample_rate or twice it; 0 means cq.sample_rate):
// `read(buffer, n)` returns how many it wrote, 0 at the end.
OnsetCurve onset_curve_of_samples_source(const std::function<size_t(float*, size_t)>& read, const ConstantQConfig& cq,
                                         double input_rate = 0);
OnsetCurve onset_curve_of_samples(const std::vector<float>& samples, const ConstantQConfig& cq = beat_cq_config());

struct BeatTrackerParams {
  double min_bpm = 50, max_bpm = 220;
  // Centre of the log-normal tempo prior that picks the tempo octave. 140 rather than the usual 120: the
  // fast songs of the reference set (170-200 bpm metal, a 180-bpm ragtime) are annotated at their fast
  // pulse, and at 120 they were tracked at half tempo; slower songs keep their tempo because the
  // autocorrelation at twice the period is then weak.
  double prior_bpm = 140;
  double prior_octaves = 1.0;    // its width
  double window_s = 8.0, hop_s = 1.0;
  double tempo_change_penalty = 8.0;  // Viterbi cost per octave of tempo change between windows
  double tightness = 6.0;        // DP: how strongly inter-beat intervals keep to the local period
  // Half-width of the moving mean subtracted from the onset evidence: onsets count above their last and
  // next second (F 0.735 with a quarter second, 0.745-0.752 from 1 s to 4 s).
  double mean_window_s = 1.0;
  // A tempo's evidence: the autocorrelation at its lag, plus w2 and w3 times that at twice and three
  // times the lag (a beat period repeats at its multiples). Measured on the reference clips: 0.5 and 0.33
  // gave F 0.752, 0.75-1.0 and 0.33-0.5 give 0.776-0.778 (a 4:3 tempo error on one song goes).
  double w2 = 1.0, w3 = 0.5;
  // The onset evidence for tempo and phase: the complex spectral difference, weighted against the
  // paper's D(t). D alone scored F 0.525 on the reference clips, the complex difference alone 0.734, and
  // any mix of the two less than that (D favours off-beat chords; see rt/complex_onset.hpp).
  double d_weight = 0.0;
  double csd_weight = 1.0;
  // See swing_phase_check; 0 turns it off.
  double swing_ratio = 2.0;
  // See low_phase_check; 0 turns it off.
  double low_ratio = 1.5;
};

struct BeatResult {
  std::vector<double> beats;       // seconds
  std::vector<double> window_bpm;  // tempo per analysis window
  double tempo_bpm = 0;            // median
  bool silent = false;
};

// Moves beat frames that sit on swung off-beats onto the beats (see beat_tracker.cpp).
void swing_phase_check(std::vector<int>& beat_frames, const std::vector<double>& onset_evidence, double ratio);

// Moves beat frames by half a period when the low band's onsets fall between them, not on them.
void low_phase_check(std::vector<int>& beat_frames, const std::vector<double>& low_onsets, double ratio);

BeatResult track_beats(const OnsetCurve& onsets, const BeatTrackerParams& params = {});

}  // namespace d2m
