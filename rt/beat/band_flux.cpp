#include "band_flux.hpp"

#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace d2m {

BandFlux::BandFlux(const BandFluxConfig& c) : cfg_(c) {
  const int n = c.window;
  ring_.assign(static_cast<size_t>(n), 0.0f);
  frame_.assign(static_cast<size_t>(n), 0.0f);
  hann_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) hann_[static_cast<size_t>(i)] = 0.5f - 0.5f * std::cos(2 * std::numbers::pi_v<float> * i / n);
  spectrum_.assign(static_cast<size_t>(n + 2), 0.0f);
  mag_.assign(static_cast<size_t>(n / 2 + 1), 0.0f);
  fft_ = kiss_fftr_alloc(n, 0, nullptr, nullptr);
  // Band centres on every semitone from A0 (27.5 Hz), on the nearest FFT bin; a centre that falls on
  // the bin of the one before is dropped, so the lowest bands are one bin each.
  const double bin_hz = c.sample_rate / n;
  const double top = std::min(17000.0, 0.45 * c.sample_rate);
  std::vector<int> centre, semitone;
  for (int k = 0;; ++k) {
    const double f = 27.5 * std::pow(2.0, k / 12.0);
    if (f > top) break;
    const int b = std::max(1, static_cast<int>(std::lround(f / bin_hz)));
    if (centre.empty() || b > centre.back()) centre.push_back(b), semitone.push_back(k);
  }
  for (size_t i = 1; i + 1 < centre.size(); ++i) {
    const int l = centre[i - 1], m = centre[i], r = centre[i + 1];
    lo_.push_back(l + 1 < m ? l + 1 : m);
    hi_.push_back(r);
    wofs_.push_back(static_cast<int>(weight_.size()));
    float sum = 0;
    const size_t first = weight_.size();
    for (int k = lo_.back(); k < r; ++k) {
      const float w = k <= m ? (m == l ? 1.0f : static_cast<float>(k - l) / static_cast<float>(m - l))
                             : static_cast<float>(r - k) / static_cast<float>(r - m);
      weight_.push_back(w);
      sum += w;
    }
    // Each band sums to one, so that wide bands do not outweigh narrow ones.
    for (size_t k = first; k < weight_.size(); ++k) weight_[k] /= sum;
    if (m * bin_hz < c.split_hz) split_band_ = static_cast<int>(lo_.size());
    // Chroma only where the bands are single semitones (above about 260 Hz at 2048 samples) and below the
    // range where harmonics blur the pitch class.
    const double hz = 27.5 * std::pow(2.0, semitone[i] / 12.0);
    const bool single = semitone[i] - semitone[i - 1] == 1 && semitone[i + 1] - semitone[i] == 1;
    pitch_class_.push_back(single && hz >= 260.0 && hz <= 3500.0 ? semitone[i] % 12 : -1);
  }
  recent_frames_ = std::max(1, static_cast<int>(std::lround(c.chroma_recent_s * c.sample_rate / c.hop)));
  const int past = std::max(1, static_cast<int>(std::lround(c.chroma_s * c.sample_rate / c.hop)));
  chroma_ring_.assign(static_cast<size_t>(12 * (recent_frames_ + past)), 0.0f);
  bands_.assign(lo_.size(), 0.0f);
  prev_.assign(lo_.size(), 0.0f);
}

BandFlux::~BandFlux() { kiss_fftr_free(fft_); }

void BandFlux::reset() {
  std::fill(ring_.begin(), ring_.end(), 0.0f);
  std::fill(prev_.begin(), prev_.end(), 0.0f);
  std::fill(chroma_ring_.begin(), chroma_ring_.end(), 0.0f);
  chroma_sum_ = {};
  recent_sum_ = {};
  chroma_at_ = 0;
  chroma_ = {};
  mean_ = {};
  frames_ = 0;
}

FluxFrame BandFlux::process(const float* hop_samples) {
  const auto hop = static_cast<size_t>(cfg_.hop);
  std::move(ring_.begin() + static_cast<long>(hop), ring_.end(), ring_.begin());
  std::copy(hop_samples, hop_samples + hop, ring_.end() - static_cast<long>(hop));
  for (size_t i = 0; i < ring_.size(); ++i) frame_[i] = ring_[i] * hann_[i];
  kiss_fftr(fft_, frame_.data(), reinterpret_cast<kiss_fft_cpx*>(spectrum_.data()));
  for (size_t k = 0; k < mag_.size(); ++k) mag_[k] = std::sqrt(spectrum_[2 * k] * spectrum_[2 * k] + spectrum_[2 * k + 1] * spectrum_[2 * k + 1]);
  for (size_t b = 0; b < bands_.size(); ++b) {
    const float* w = &weight_[static_cast<size_t>(wofs_[b])];
    float s = 0;
    for (int k = lo_[b]; k < hi_[b]; ++k) s += w[k - lo_[b]] * mag_[static_cast<size_t>(k)];
    bands_[b] = std::log1p(s);
  }
  std::array<double, kFluxBands> flux{};
  const size_t nb = bands_.size();
  Chroma& chroma = chroma_;
  chroma = {};
  for (size_t b = 0; b < nb; ++b) {
    const float ref = std::max({prev_[b], b > 0 ? prev_[b - 1] : 0.0f, b + 1 < nb ? prev_[b + 1] : 0.0f});
    const float rise = bands_[b] - ref;
    if (rise > 0) flux[static_cast<int>(b) < split_band_ ? 0 : 1] += rise;
    if (pitch_class_[b] >= 0) chroma[static_cast<size_t>(pitch_class_[b])] += bands_[b];
  }
  std::swap(prev_, bands_);
  // Harmonic change: the chroma of the last chroma_recent_s seconds against that of the chroma_s
  // seconds before them (running sums over one ring: a frame leaves the recent window into the past one).
  {
    const int ring = static_cast<int>(chroma_ring_.size() / 12);
    float* slot = &chroma_ring_[static_cast<size_t>(12 * chroma_at_)];  // the oldest frame: leaves the past window
    const float* moving = &chroma_ring_[static_cast<size_t>(12 * ((chroma_at_ + ring - recent_frames_) % ring))];  // recent -> past
    for (size_t k = 0; k < 12; ++k) {
      chroma_sum_[k] += moving[k] - slot[k];
      recent_sum_[k] += chroma[k] - moving[k];
      slot[k] = chroma[k];
    }
    chroma_at_ = (chroma_at_ + 1) % ring;
    double dot = 0, na = 0, nm = 0;
    for (size_t k = 0; k < 12; ++k)
      dot += recent_sum_[k] * chroma_sum_[k], na += recent_sum_[k] * recent_sum_[k], nm += chroma_sum_[k] * chroma_sum_[k];
    flux[2] = na > 1e-9 && nm > 1e-9 ? std::max(0.0, 1.0 - dot / std::sqrt(na * nm)) : 0.0;
  }
  // The running mean is exact over the first mean_s seconds, then forgets at that rate.
  ++frames_;
  const double a = std::max(1.0 / static_cast<double>(frames_), 1.0 / (cfg_.mean_s * frame_rate()));
  FluxFrame out{};
  for (int r = 0; r < kFluxBands; ++r) {
    mean_[static_cast<size_t>(r)] += a * (flux[static_cast<size_t>(r)] - mean_[static_cast<size_t>(r)]);
    const double m = mean_[static_cast<size_t>(r)];
    out[static_cast<size_t>(r)] = m > 1e-4 ? static_cast<float>(std::log1p(flux[static_cast<size_t>(r)] / m)) : 0.0f;
  }
  return out;
}

}  // namespace d2m
