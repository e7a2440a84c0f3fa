#pragma once
// Offline beats, downbeats and meter from one model (rt/beat): the band-flux features of the whole
// song, decoded by Viterbi through the bar-pointer state space with the rhythm model as observations.
// The live tracker (rt/beat/online_bar_tracker) forward-filters the same space on the same features.
#include <string>
#include <vector>

#include "rt/beat/bar_pointer.hpp"
#include "rt/beat/band_flux.hpp"
#include "rt/beat/beat_network.hpp"
#include "rt/beat/rhythm_model.hpp"

namespace d2m {

struct FluxFeatures {
  double frame_rate = 0;
  double time_offset = 0;  // seconds of frame 0
  std::vector<FluxFrame> frames;
  std::vector<Chroma> chroma;  // per frame
  int bands = 0;               // BandFlux::bands(): the log-magnitude spectrogram, frame after frame
  std::vector<float> spectrogram;
  double rms = 0;           // of the whole signal, to tell silence from music
  // The audio decimated as Queen Mary's DownBeat reads it (offline/music/downbeat_phase), and its source rate.
  std::vector<float> decimated;
  double sample_rate = 0;
  double frame_time(size_t k) const { return time_offset + static_cast<double>(k) / frame_rate; }
};

// Streams the file at 44.1 kHz through BandFlux. Throws InputError for unreadable audio.
FluxFeatures flux_features_of_file(const std::string& path, const BandFluxConfig& config = {});
FluxFeatures flux_features_of_samples(const std::vector<float>& samples, const BandFluxConfig& config = {});

// A song whose RMS is below this (-70 dBFS) is taken for digital silence or near it: dither, hum or a
// fade's tail, with nothing to follow.
inline constexpr double kSilentRms = 3e-4;

struct BarBeats {
  std::vector<double> beats;       // seconds
  std::vector<int> beat_in_bar;    // 1 = downbeat, per beat
  std::vector<double> downbeats;   // seconds
  int meter = 0;                   // the meter most of the song's bars have
  double tempo_bpm = 0;            // median
  bool silent = false;
};

// The tempo range a user may give (--min-bpm / --max-bpm, the web form): within 40-240 bpm, since the
// state space grows with the slowest period (and with it the live callback's work), and at least 10 %
// wide, room for a song's own drift. Empty when valid, else what is wrong.
inline constexpr double kSlowestUserBpm = 40, kFastestUserBpm = 240;
std::string tempo_range_problem(double min_bpm, double max_bpm);

BarBeats track_bar_beats(const FluxFeatures& features, const RhythmModel& model = RhythmModel::builtin(),
                         const BarPointerConfig& config = {});

// What the bar pointer hears: the beat network's activations (rt/beat/beat_activation_model.hpp), or
// the rhythm model's Gaussians over the band flux. The network is the default wherever d2m is built
// with one (data/beat-network/); the rhythm model remains for a model a user trains.
struct BeatObservations {
  const BeatNetwork* network = nullptr;  // when set, its activations
  const RhythmModel* model = nullptr;    // else this model (the built-in one when null)
  // The activations' observation weight (the model's is the config's), chosen on the clips outside
  // gtzan (bench/beat_network_experiments.md).
  double network_weight = 0.3;
  // Where the bars come from: the decoded path's own bar positions; song-level repetitions and chord
  // changes (with_song_bars, the rhythm model's default); or, with the network (its default), the
  // network's downbeat probability and the spectral change at the decoded beats (with_downbeat_phase).
  enum class Bars { path, song, downbeat };
  Bars bars = Bars::song;
  static BeatObservations defaults();
  // The structure the state space is built on: the model, or the activations' two kinds of beat.
  const RhythmModel& structure() const;
};
BarBeats track_bar_beats(const FluxFeatures& features, const BeatObservations& observations, const BarPointerConfig& config = {});
// The network's (no beat, beat, downbeat) probabilities per frame of the features.
std::vector<float> network_activations(const FluxFeatures& features, const BeatNetwork& network);
// The configuration track_bar_beats decodes with, at the features' frame rate.
BarPointerConfig bar_pointer_config_for(double frame_rate, const BarPointerConfig& config = {});
// Its second half, for a caller that decoded the path itself (BarPointerViterbi, beside the reading):
// beats, bars and tempo from the decoded path and the features it came from.
BarBeats bar_beats_of_path(const FluxFeatures& features, const std::vector<DecodedBeat>& path, const RhythmModel& model = RhythmModel::builtin());
// The last step of track_bar_beats: the bars from song-level evidence, on the decoded beats. The meter
// is the one of the model's meters the song repeats in (offline/music/bar_repetition_meter; the decoded one
// when the song is too short to say), the bar lines where its chords change most
// (offline/music/chord_change_phase). The bar
// pointer's own bars are kept when there is no chroma to go by. `features` needs its chroma.
BarBeats with_song_bars(const FluxFeatures& features, BarBeats decoded, const RhythmModel& model = RhythmModel::builtin());
// Relabels every beat's place in its bar: beats phase, phase + meter, ... are downbeats.
void set_bar_phase(BarBeats& beats, int meter, int phase);

}  // namespace d2m
