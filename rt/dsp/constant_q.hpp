#pragma once
// Constant-Q transform with semitone bins (C3-C6 by default, as in the paper), Brown-Puckette sparse
// spectral kernels on KissFFT. One object serves whole songs and the audio callback alike: process()
// takes the newest `hop` samples, allocates nothing, takes no lock, and its work is fixed per call.
#include <complex>
#include <cstddef>
#include <vector>

struct kiss_fftr_state;

namespace d2m {

struct ConstantQConfig {
  double sample_rate = 22050.0;
  double min_hz = 130.8128;     // C3
  int bins_per_octave = 12;
  int bins = 37;                // C3 to C6 inclusive
  int hop = 256;                // samples per frame
  double sparsity = 1e-4;       // kernel entries below this fraction of the bin's peak are dropped
  // Window length as a multiple of the classic Q fs / f_k. At 2 the Hann window's first spectral null
  // falls on the neighbouring semitone (neighbours >= 20 dB down); at 1 windows are half as long, for
  // onset timing rather than pitch selectivity.
  double window_scale = 2.0;
  // If > 0, no window is longer than this many samples. Low bins then lose semitone resolution but stop
  // smearing onsets over a quarter of a second: for onset detection, not for pitch.
  int max_window = 0;
};

class ConstantQ {
 public:
  explicit ConstantQ(const ConstantQConfig& config);
  ~ConstantQ();
  ConstantQ(const ConstantQ&) = delete;
  ConstantQ& operator=(const ConstantQ&) = delete;

  const ConstantQConfig& config() const { return cfg_; }
  int bins() const { return cfg_.bins; }
  int fft_size() const { return fft_size_; }
  double bin_hz(int k) const;
  // Samples between the newest input sample and the time a frame's magnitudes describe (the centre
  // of the analysis window).
  int latency_samples() const { return fft_size_ / 2; }

  // Pushes `hop` new samples and writes `bins` magnitudes for the window ending with them.
  void process(const float* hop_samples, float* magnitudes);
  // The complex coefficients of the window `frame` (fft_size samples), for tests against a direct sum.
  void transform(const float* frame, std::complex<double>* coefficients);
  void reset();

 private:
  struct Entry {
    int fft_bin;
    std::complex<float> weight;
  };
  // Applies bin k's sparse kernel to the spectrum of the last FFT.
  std::complex<float> bin_value(size_t k) const;

  ConstantQConfig cfg_;
  int fft_size_ = 0;
  kiss_fftr_state* fft_ = nullptr;
  std::vector<std::vector<Entry>> kernel_;  // per CQ bin, sparse conj(FFT of temporal kernel) / N
  std::vector<float> ring_;                 // the last fft_size samples, oldest first after rotation
  std::vector<float> window_;
  std::vector<std::complex<float>> spectrum_;
  size_t write_ = 0;
};

}  // namespace d2m
