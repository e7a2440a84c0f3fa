#pragma once
// Which beat of the bar opens it, from two kinds of evidence at the decoded beats, each standardised
// over the song and added with equal weight (no weight to tune): the beat network's downbeat
// probability at each beat, and how much the bass spectrum changes across each beat. The second is
// Davies & Plumbley's (2006) spectral difference as Queen Mary's DownBeat computes it: the audio at
// 1/16 of its rate, one spectrum per beat interval (a Hann-windowed frame of 1.3 s at most, its local
// mean removed), the Jensen-Shannon divergence of consecutive ones below about 340 Hz. The network hears
// the kick and the accent of a bar line; the spectral change hears the bass and the harmony move,
// which they do at bar lines in every style with chords. Song-level: one bar phase for the whole song,
// at the decoded meter. Written here rather than linked from libqm-dsp because that library exports its
// own double-precision kiss_fft symbols, which collide with the KissFFT rt/ links in one process. Chosen
// against the bar pointer's own bar phase on the clips outside gtzan (bench/beat_network_experiments.md,
// "Bar lines").
#include <vector>

#include "offline/music/bar_beat_tracker.hpp"
#include "rt/dsp/halfband.hpp"

namespace d2m {

// Decimates the audio by 16 as it streams, hop by hop (FluxFeatures::decimated): four half-band stages.
class DownbeatDecimator {
 public:
  static constexpr int kFactor = 16;
  // The four stages' delay, in input samples.
  static constexpr int kDelay = HalfbandDecimator::kDelay * (1 + 2 + 4 + 8);
  void push(const float* hop, size_t n);  // n a multiple of 16
  const std::vector<float>& decimated() const { return out_; }

 private:
  HalfbandDecimator half_[4];
  std::vector<float> buf_, out_;
};

// The change of the bass spectrum across each beat (seconds), one value per beat, from the features'
// decimated audio; the first beat and any past the audio, which lack an interval on one side, get the
// song's mean. Empty for fewer than three beats.
std::vector<double> spectral_change_at(const FluxFeatures& features, const std::vector<double>& beats);

// The phase p in [0, meter) such that beats p, p + meter, ... are downbeats, from the two evidences
// (one value per beat each); -1 when there are fewer than two bars.
int downbeat_phase(const std::vector<double>& network_downbeat, const std::vector<double>& spectral_change, int meter);

// The beat network's downbeat probability at each beat: its largest within a frame window of the beat's
// frame (the activations' peak may sit a frame or two off the decoded beat).
std::vector<double> network_downbeat_at(const FluxFeatures& features, const std::vector<float>& activations, const std::vector<double>& beats,
                                        double network_offset_s);

// The decoded beats relabelled with the phase from downbeat_phase (the meter kept); unchanged when
// silent, without a meter, or too short to say.
BarBeats with_downbeat_phase(BarBeats decoded, const std::vector<double>& network_downbeat, const std::vector<double>& spectral_change);

}  // namespace d2m
