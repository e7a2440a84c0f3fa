#include "complex_onset.hpp"

#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace d2m {
ComplexOnset::ComplexOnset(int window, int hop)
    : window_(window), hop_(hop), ring_(static_cast<size_t>(window), 0.0f), hann_(static_cast<size_t>(window)),
      frame_(static_cast<size_t>(window)), spectrum_(static_cast<size_t>(window + 2)), mag1_(static_cast<size_t>(window / 2 + 1), 0.0f),
      u1_(2 * mag1_.size(), 0.0f), u2_(2 * mag1_.size(), 0.0f) {
  for (size_t k = 0; k < mag1_.size(); ++k) u1_[2 * k] = u2_[2 * k] = 1.0f;
  fft_ = kiss_fftr_alloc(window, 0, nullptr, nullptr);
  for (int i = 0; i < window; ++i) hann_[static_cast<size_t>(i)] = 0.5f - 0.5f * std::cos(2 * std::numbers::pi_v<float> * i / window);
}

ComplexOnset::~ComplexOnset() { kiss_fftr_free(fft_); }

float ComplexOnset::process(const float* hop_samples) {
  std::move(ring_.begin() + hop_, ring_.end(), ring_.begin());
  std::copy(hop_samples, hop_samples + hop_, ring_.end() - hop_);
  for (size_t i = 0; i < ring_.size(); ++i) frame_[i] = ring_[i] * hann_[i];
  kiss_fftr(fft_, frame_.data(), reinterpret_cast<kiss_fft_cpx*>(spectrum_.data()));
  // With unit phasors u = X / |X|, the prediction is |X1| u1^2 conj(u2): the same as rotating by the
  // phase deviation princarg(phi - 2 phi1 + phi2), without a single trigonometric call.
  double sum = 0;
  for (size_t k = 0; k < mag1_.size(); ++k) {
    const float re = spectrum_[2 * k], im = spectrum_[2 * k + 1];
    const float mag = std::sqrt(re * re + im * im);
    const float ur = mag > 0 ? re / mag : 1.0f, ui = mag > 0 ? im / mag : 0.0f;
    const float r1 = u1_[2 * k], i1 = u1_[2 * k + 1], r2 = u2_[2 * k], i2 = u2_[2 * k + 1];
    const float sr = r1 * r1 - i1 * i1, si = 2 * r1 * i1;            // u1^2
    const float pr = mag1_[k] * (sr * r2 + si * i2), pi = mag1_[k] * (si * r2 - sr * i2);  // |X1| u1^2 conj(u2)
    sum += std::sqrt((re - pr) * (re - pr) + (im - pi) * (im - pi));
    u2_[2 * k] = r1, u2_[2 * k + 1] = i1;
    u1_[2 * k] = ur, u1_[2 * k + 1] = ui;
    mag1_[k] = mag;
  }
  return static_cast<float>(sum);
}

}  // namespace d2m
