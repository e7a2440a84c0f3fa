#pragma once
// The features of the bar-pointer tracker, per frame:
// - spectral flux of a log-frequency, log-magnitude spectrogram in two regions, below split_hz (kick,
//   bass) and above (snare, hats, chords, skanks), so that the rhythm model can tell a kick on the beat
//   from a hat or a guitar off it. 12 triangular bands per octave on the equal-tempered semitones from
//   A0 to 17 kHz on the FFT bins (bands narrower than a bin merged), log(1 + |X|), and the half-wave
//   rectified rise over the previous frame's band maximum of three neighbours (SuperFlux, Böck & Widmer
//   2013: vibrato does not count as onsets);
// - harmonic change: the cosine distance between the chroma (the semitone bands of 260 Hz-3.5 kHz
//   folded into 12 pitch classes) of the last 0.2 s and that of the half second before. Chords change
//   on downbeats far more often than elsewhere, and onsets alone barely tell a downbeat from beat 3.
// Each feature is divided by a causal running mean of itself and compressed, log(1 + x / mean), so that
// the mix does not move the tracker, and loudness little: the log(1 + |X|) before the flux is linear in
// quiet bands and logarithmic in loud ones, so 20 dB down moves a few songs' beats (bench/
// rhythm_model_experiments.md, "The input's level"). Hann frames of 2048 samples every hop (512 at
// 44.1 kHz: 86 frames/s).
//
// Everything is allocated at construction; process() allocates nothing and does a bounded amount of work.
#include <array>
#include <vector>

typedef struct kiss_fftr_state* kiss_fftr_cfg;

namespace d2m {

constexpr int kFluxBands = 3;  // low flux, high flux, harmonic change
using FluxFrame = std::array<float, kFluxBands>;
using Chroma = std::array<float, 12>;  // per pitch class, C first

struct BandFluxConfig {
  double sample_rate = 44100.0;
  int window = 2048;
  int hop = 512;
  double split_hz = 250.0;  // low region below, high region above (Krebs, Böck & Widmer 2013)
  double mean_s = 5.0;      // memory of the running mean the features are measured against
  double chroma_s = 0.5;         // the harmonic change compares the recent chroma with this much before it
  double chroma_recent_s = 0.2;  // the recent window (one frame's chroma is a melody note, not a chord)
};

class BandFlux {
 public:
  explicit BandFlux(const BandFluxConfig& config = {});
  ~BandFlux();
  BandFlux(const BandFlux&) = delete;
  BandFlux& operator=(const BandFlux&) = delete;

  // Feeds `hop` samples; returns the normalised features of the frame that ends with them.
  FluxFrame process(const float* hop_samples);
  // From the newest sample to the instant the newest feature describes (half a window, less the half
  // hop between the two frames whose difference it is).
  int latency_samples() const { return cfg_.window / 2 + cfg_.hop / 2; }
  double frame_rate() const { return cfg_.sample_rate / cfg_.hop; }
  // The chroma of the frame process() last made (the harmonic change compares windows of these).
  const Chroma& chroma() const { return chroma_; }
  // The log-magnitude spectrogram frame process() last made, log(1 + |X|) per semitone band: the input
  // of the beat network (rt/beat/beat_network.hpp). bands() of them.
  const float* band_magnitudes() const { return prev_.data(); }
  int bands() const { return static_cast<int>(prev_.size()); }
  const BandFluxConfig& config() const { return cfg_; }
  void reset();

 private:
  BandFluxConfig cfg_;
  kiss_fftr_cfg fft_ = nullptr;
  std::vector<float> ring_, hann_, frame_, spectrum_, mag_;
  // Triangular filters: band b takes bins [lo_[b], hi_[b]) with weights from weight_ at wofs_[b].
  std::vector<int> lo_, hi_, wofs_;
  std::vector<float> weight_;
  int split_band_ = 0;  // first band of the high region
  std::vector<int> pitch_class_;  // per band: 0-11, or -1 outside the chroma range
  std::vector<float> bands_, prev_;
  std::vector<float> chroma_ring_;  // chroma of the last chroma_s seconds, 12 per frame
  std::array<double, 12> chroma_sum_{}, recent_sum_{};  // the past and recent windows
  Chroma chroma_{};
  int recent_frames_ = 1;
  int chroma_at_ = 0;
  std::array<double, kFluxBands> mean_{};
  long frames_ = 0;
};

}  // namespace d2m
