#pragma once
// The paper's onset component D(t) (eq. 7) of a whole song, for its figures (Fig. 2) beside the beats.
// The beats themselves come from offline/music/bar_beat_tracker.
#include <functional>
#include <string>
#include <vector>

#include "rt/dsp/constant_q.hpp"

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

// Streams the file (read at twice the CQT's rate, 44.1 kHz) through the constant-Q transform and the
// onset detector, on the signal halved to 22.05 kHz.
OnsetCurve onset_curve_of_file(const std::string& path, const ConstantQConfig& cq = beat_cq_config());
// From any source of samples at `input_rate` (cq.sample_rate or twice it; 0 means cq.sample_rate):
// `read(buffer, n)` returns how many it wrote, 0 at the end.
OnsetCurve onset_curve_of_samples_source(const std::function<size_t(float*, size_t)>& read, const ConstantQConfig& cq,
                                         double input_rate = 0);
OnsetCurve onset_curve_of_samples(const std::vector<float>& samples, const ConstantQConfig& cq = beat_cq_config());

}  // namespace d2m
