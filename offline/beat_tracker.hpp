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
  double rms = 0;            // of the whole signal, to tell silence from music
  double duration_s = 0;
};

// The CQT used for beats: rt's onset_cq_config() (C2-C8, short windows, 22.05 kHz, 256-sample hops).
ConstantQConfig beat_cq_config();

// Streams the file through the constant-Q transform and the onset detector.
OnsetCurve onset_curve_of_file(const std::string& path, const ConstantQConfig& cq = beat_cq_config());
// From any source of samples at cq.sample_rate: `read(buffer, n)` returns how many it wrote, 0 at the end.
OnsetCurve onset_curve_of_samples_source(const std::function<size_t(float*, size_t)>& read, const ConstantQConfig& cq);
OnsetCurve onset_curve_of_samples(const std::vector<float>& samples, const ConstantQConfig& cq = beat_cq_config());

struct BeatTrackerParams {
  double min_bpm = 50, max_bpm = 220;
  double prior_bpm = 120;        // centre of the log-normal tempo prior that picks the tempo octave
  double prior_octaves = 1.0;    // its width
  double window_s = 8.0, hop_s = 1.0;
  double tempo_change_penalty = 8.0;  // Viterbi cost per octave of tempo change between windows
  double tightness = 6.0;        // DP: how strongly inter-beat intervals keep to the local period
};

struct BeatResult {
  std::vector<double> beats;       // seconds
  std::vector<double> window_bpm;  // tempo per analysis window
  double tempo_bpm = 0;            // median
  bool silent = false;
};

BeatResult track_beats(const OnsetCurve& onsets, const BeatTrackerParams& params = {});

}  // namespace d2m
