#include "constant_q.hpp"

#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace d2m {

double ConstantQ::bin_hz(int k) const { return cfg_.min_hz * std::pow(2.0, static_cast<double>(k) / cfg_.bins_per_octave); }

ConstantQ::ConstantQ(const ConstantQConfig& c) : cfg_(c) {
  if (c.bins <= 0 || c.bins_per_octave <= 0 || c.hop <= 0 || c.sample_rate <= 0) throw std::invalid_argument("bad CQT config");
  if (bin_hz(c.bins - 1) >= c.sample_rate / 2) throw std::invalid_argument("CQT top bin above Nyquist");
  const double q = c.window_scale / (std::pow(2.0, 1.0 / c.bins_per_octave) - 1.0);
  auto window_of = [&](double f) {
    const int n = static_cast<int>(std::ceil(q * c.sample_rate / f));
    return c.max_window > 0 ? std::min(n, c.max_window) : n;
  };
  const int longest = window_of(c.min_hz);
  fft_size_ = 1;
  while (fft_size_ < std::max(longest, c.hop)) fft_size_ *= 2;
  fft_ = kiss_fftr_alloc(fft_size_, 0, nullptr, nullptr);
  ring_.assign(static_cast<size_t>(fft_size_), 0.0f);
  window_.assign(static_cast<size_t>(fft_size_), 0.0f);
  spectrum_.assign(static_cast<size_t>(fft_size_ / 2 + 1), {});

  // Temporal kernel of bin k: a Hann-windowed complex exponential of length N_k centred in the frame,
  // normalised by N_k. Its spectrum is concentrated around f_k, so few FFT bins matter.
  std::vector<float> re(static_cast<size_t>(fft_size_)), im(re.size());
  std::vector<kiss_fft_cpx> fre(spectrum_.size()), fim(spectrum_.size());
  kernel_.resize(static_cast<size_t>(c.bins));
  for (int k = 0; k < c.bins; ++k) {
    const double f = bin_hz(k);
    const int n = window_of(f);
    const int start = (fft_size_ - n) / 2;
    std::fill(re.begin(), re.end(), 0.0f);
    std::fill(im.begin(), im.end(), 0.0f);
    for (int i = 0; i < n; ++i) {
      const double w = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * (i + 0.5) / n);
      const double ph = 2.0 * std::numbers::pi * f * i / c.sample_rate;
      re[static_cast<size_t>(start + i)] = static_cast<float>(w * std::cos(ph) / n);
      im[static_cast<size_t>(start + i)] = static_cast<float>(w * std::sin(ph) / n);
    }
    kiss_fftr(fft_, re.data(), fre.data());
    kiss_fftr(fft_, im.data(), fim.data());
    // X[k] = sum_n x[n] conj(h[n]) = (1/N) sum_j X_fft[j] conj(H[j]) over the full spectrum (Parseval).
    // For real x, X_fft[N-j] = conj(X_fft[j]); H = FFT(re) + i FFT(im) with both halves known from the
    // real FFTs. So the sum runs over j = 0..N/2 with weight conj(H[j]) on X_fft[j] and conj(H[N-j])
    // on conj(X_fft[j]); the second is stored with a negative fft_bin.
    double peak = 0.0;
    for (size_t j = 0; j < spectrum_.size(); ++j)
      peak = std::max(peak, std::abs(std::complex<double>(fre[j].r, fre[j].i) + std::complex<double>(-fim[j].i, fim[j].r)));
    for (size_t j = 0; j < spectrum_.size(); ++j) {
      const std::complex<double> r(fre[j].r, fre[j].i), s(fim[j].r, fim[j].i);
      const std::complex<double> kpos = r + std::complex<double>(0, 1) * s;
      const std::complex<double> kneg = std::conj(r) + std::complex<double>(0, 1) * std::conj(s);
      const bool interior = j != 0 && j != spectrum_.size() - 1;
      if (std::abs(kpos) >= c.sparsity * peak)
        kernel_[static_cast<size_t>(k)].push_back({static_cast<int>(j), std::complex<float>(std::conj(kpos) / double(fft_size_))});
      if (interior && std::abs(kneg) >= c.sparsity * peak)
        kernel_[static_cast<size_t>(k)].push_back({-static_cast<int>(j), std::complex<float>(std::conj(kneg) / double(fft_size_))});
    }
  }
}

ConstantQ::~ConstantQ() { kiss_fftr_free(fft_); }

void ConstantQ::reset() {
  std::fill(ring_.begin(), ring_.end(), 0.0f);
  write_ = 0;
}

std::complex<float> ConstantQ::bin_value(size_t k) const {
  std::complex<float> acc{};
  for (const Entry& e : kernel_[k]) {
    if (e.fft_bin >= 0) acc += spectrum_[static_cast<size_t>(e.fft_bin)] * e.weight;
    else acc += std::conj(spectrum_[static_cast<size_t>(-e.fft_bin)]) * e.weight;
  }
  return acc;
}

void ConstantQ::transform(const float* frame, std::complex<double>* out) {
  kiss_fftr(fft_, frame, reinterpret_cast<kiss_fft_cpx*>(spectrum_.data()));
  for (size_t k = 0; k < kernel_.size(); ++k) {
    out[k] = bin_value(k);
  }
}

void ConstantQ::process(const float* hop_samples, float* magnitudes) {
  const size_t n = ring_.size();
  const auto hop = static_cast<size_t>(cfg_.hop);
  for (size_t i = 0; i < hop;) {  // in runs up to the ring's end
    const size_t run = std::min(hop - i, n - write_);
    std::copy(hop_samples + i, hop_samples + i + run, ring_.begin() + static_cast<long>(write_));
    i += run;
    write_ = (write_ + run) % n;
  }
  // Unroll the ring oldest-first into the FFT input.
  std::copy(ring_.begin() + static_cast<long>(write_), ring_.end(), window_.begin());
  std::copy(ring_.begin(), ring_.begin() + static_cast<long>(write_), window_.begin() + static_cast<long>(n - write_));
  kiss_fftr(fft_, window_.data(), reinterpret_cast<kiss_fft_cpx*>(spectrum_.data()));
  for (size_t k = 0; k < kernel_.size(); ++k) {
    magnitudes[k] = std::abs(bin_value(k));
  }
}

}  // namespace d2m
