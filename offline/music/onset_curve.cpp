#include "onset_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "rt/audio/audio_file.hpp"
#include "rt/dsp/halfband.hpp"
#include "rt/dsp/onset.hpp"

namespace d2m {

OnsetCurve onset_curve_of_samples_source(const std::function<size_t(float*, size_t)>& next_block, const ConstantQConfig& cfg,
                                         double input_rate) {
  if (input_rate <= 0) input_rate = cfg.sample_rate;
  const int factor = std::abs(input_rate - 2 * cfg.sample_rate) < 1e-6 ? 2 : 1;
  if (factor == 1 && std::abs(input_rate - cfg.sample_rate) > 1e-6)
    throw std::invalid_argument("onset curve: input rate must be the CQT's rate or twice it");
  ConstantQ cq(cfg);
  OnsetDetector od(cq.bins());
  HalfbandDecimator half;
  OnsetCurve out;
  out.frame_rate = cfg.sample_rate / cfg.hop;
  // X frame i (the i-th push) is centred at hop*(i+1) - fft/2 samples. The i-th push returns D for
  // frame i-1, from X(i-1) and X(i): the onset lies half a hop after frame i-1's centre. Pushes 0 and 1
  // return nothing, so stored value j belongs to frame j+1. At twice the rate, the decimator delays
  // the CQT's input by 31 input samples.
  const double decimator_delay_s = factor == 2 ? (HalfbandDecimator::kTaps - 1) / 2.0 / input_rate : 0.0;
  out.time_offset = (2.5 * cfg.hop - cq.latency_samples()) / cfg.sample_rate - decimator_delay_s;
  std::vector<float> block(static_cast<size_t>(factor * cfg.hop)), hop(static_cast<size_t>(cfg.hop)), mags(static_cast<size_t>(cq.bins()));
  double ss = 0;
  size_t total = 0;
  long pushes = 0;
  auto push = [&] {
    if (factor == 2) half.process(block.data(), block.size(), hop.data());
    else std::copy(block.begin(), block.end(), hop.begin());
    cq.process(hop.data(), mags.data());
    const float d = od.push(mags.data());
    if (pushes++ >= 2) out.d.push_back(d);
  };
  for (;;) {
    const size_t n = next_block(block.data(), block.size());
    if (n == 0) break;
    std::fill(block.begin() + static_cast<long>(n), block.end(), 0.0f);
    for (size_t i = 0; i < n; ++i) ss += double(block[i]) * block[i];
    total += n;
    push();
  }
  // Flush with silence until the last real sample has passed the window centre.
  std::fill(block.begin(), block.end(), 0.0f);
  for (int i = 0; i < cq.latency_samples() / cfg.hop + 1; ++i) push();
  out.rms = total ? std::sqrt(ss / static_cast<double>(total)) : 0.0;
  out.duration_s = static_cast<double>(total) / input_rate;
  return out;
}

ConstantQConfig beat_cq_config() { return onset_cq_config(); }

OnsetCurve onset_curve_of_file(const std::string& path, const ConstantQConfig& cq) {
  AudioFileReader r(path, 2 * cq.sample_rate);
  return onset_curve_of_samples_source([&](float* out, size_t n) { return r.read(out, n); }, cq, 2 * cq.sample_rate);
}

OnsetCurve onset_curve_of_samples(const std::vector<float>& s, const ConstantQConfig& cq) {
  size_t pos = 0;
  return onset_curve_of_samples_source(
      [&](float* out, size_t n) {
        const size_t k = std::min(n, s.size() - pos);
        std::copy(s.begin() + static_cast<long>(pos), s.begin() + static_cast<long>(pos + k), out);
        pos += k;
        return k;
      },
      cq);
}

}  // namespace d2m
