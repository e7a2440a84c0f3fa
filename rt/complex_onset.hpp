#pragma once
// A second onset function beside the paper's D(t): the complex spectral difference (Bello, Duxbury,
// Davies and Sandler, 2004), as the Queen Mary tracker uses it. Per bin, the frame is predicted from the
// two before it (same magnitude, phase advancing at the same rate); the onset value is the summed
// distance of the actual spectrum from the prediction. It sees soft, pitched onsets and the phase of the
// beat where log-compressed constant-Q differences favour off-beat chords.
//
// Hann-windowed frames of `window` samples every `hop`; KissFFT. Everything is allocated at construction;
// process() allocates nothing.
#include <vector>

typedef struct kiss_fftr_state* kiss_fftr_cfg;

namespace d2m {

class ComplexOnset {
 public:
  ComplexOnset(int window = 512, int hop = 256);
  ~ComplexOnset();
  ComplexOnset(const ComplexOnset&) = delete;
  ComplexOnset& operator=(const ComplexOnset&) = delete;
  // Feeds `hop` new samples; returns the onset value of the frame that ends with them.
  float process(const float* hop_samples);
  // From the newest sample to the centre of the frame the value describes.
  int latency_samples() const { return window_ / 2; }
  int hop() const { return hop_; }

 private:
  int window_, hop_;
  kiss_fftr_cfg fft_ = nullptr;
  std::vector<float> ring_, hann_, frame_;
  std::vector<float> spectrum_;  // interleaved re, im
  std::vector<float> mag1_;    // |X| of the frame before
  std::vector<float> u1_, u2_;  // unit phasors (re, im) of the two frames before
};

}  // namespace d2m
