#include "complex_onset.hpp"

#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace d2m {
namespace {

float princarg(float a) {
  const float tau = 2 * std::numbers::pi_v<float>;
  return a - tau * std::round(a / tau);
}

}  // namespace

ComplexOnset::ComplexOnset(int window, int hop)
    : window_(window), hop_(hop), ring_(static_cast<size_t>(window), 0.0f), hann_(static_cast<size_t>(window)),
      frame_(static_cast<size_t>(window)), spectrum_(static_cast<size_t>(window + 2)), mag1_(static_cast<size_t>(window / 2 + 1), 0.0f),
      phase1_(mag1_.size(), 0.0f), phase2_(mag1_.size(), 0.0f) {
  fft_ = kiss_fftr_alloc(window, 0, nullptr, nullptr);
  for (int i = 0; i < window; ++i) hann_[static_cast<size_t>(i)] = 0.5f - 0.5f * std::cos(2 * std::numbers::pi_v<float> * i / window);
}

ComplexOnset::~ComplexOnset() { kiss_fftr_free(fft_); }

float ComplexOnset::process(const float* hop_samples) {
  std::move(ring_.begin() + hop_, ring_.end(), ring_.begin());
  std::copy(hop_samples, hop_samples + hop_, ring_.end() - hop_);
  for (size_t i = 0; i < ring_.size(); ++i) frame_[i] = ring_[i] * hann_[i];
  kiss_fftr(fft_, frame_.data(), reinterpret_cast<kiss_fft_cpx*>(spectrum_.data()));
  double sum = 0;
  for (size_t k = 0; k < mag1_.size(); ++k) {
    const float re = spectrum_[2 * k], im = spectrum_[2 * k + 1];
    const float mag = std::sqrt(re * re + im * im), phase = std::atan2(im, re);
    const float dev = princarg(phase - 2 * phase1_[k] + phase2_[k]);
    const float along = mag1_[k] - mag * std::cos(dev), across = mag * std::sin(dev);
    sum += std::sqrt(along * along + across * across);
    phase2_[k] = phase1_[k], phase1_[k] = phase, mag1_[k] = mag;
  }
  return static_cast<float>(sum);
}

}  // namespace d2m
