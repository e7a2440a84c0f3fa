#pragma once
// The causal beat, downbeat and meter tracker of the audio callback: band-flux features
// (rt/beat/band_flux), the bar-pointer space forward-filtered (rt/beat/bar_pointer_filter) with the
// rhythm model the offline tracker decodes by Viterbi, and a prediction: every state of the current
// hypothesis is advanced along its deterministic path to where its next beat begins, and the most
// probable of those instants is the next beat, committed in the hop before it happens.
//
// The first beat waits until one tempo hypothesis is all but certain (first_beat_mass). From then on the
// hypothesis (tempo level and meter) changes only when another one has held more of the posterior
// for level_change_s (meter_change_s): a change of level (a period 1.25 times the current one or more,
// or 0.8 or less: 4:3, 3:2, 2:1) needs sustained evidence, and Tempo events say when one happens. Within
// a level the tempo is followed at once.
// The constant-Q magnitudes for live intensity are computed here too, on the signal halved.
//
// Everything is allocated at construction; process() and work() allocate nothing, take no lock, make no
// system call, and do a bounded amount of work (process() at most one hop's, work() a share of it).
#include <cstdint>
#include <vector>

#include <optional>

#include "bar_pointer_filter.hpp"
#include "beat_network.hpp"
#include "rt/dsp/constant_q.hpp"
#include "rt/live/event_queue.hpp"
#include "rt/dsp/halfband.hpp"

namespace d2m {

struct OnlineBarConfig {
  double sample_rate = 44100.0;  // input rate; the constant-Q transform runs at half of it
  int hop = 512;                 // input samples per hop (11.6 ms), one feature frame
  BarPointerConfig space;        // its frame_rate is set from sample_rate / hop
  // Mixing the start distribution back in every frame lets lost hypotheses regrow, but any amount cost
  // accuracy (bench/parameters.md): the off-beat regrows as fast as a new song would. A pause resets
  // instead (reset()).
  double reset_probability = 0.0;
  double level_change_s = 2.0;   // a new tempo octave must hold more of the posterior this long
  double meter_change_s = 4.0;   // and a new meter this long (bars are slower evidence than beats)
  double tempo_group = 0.08;     // periods within this relative distance are one tempo hypothesis
  // A prediction that disagrees with the schedule this many periods running re-phases it (1, 2 and 4
  // made no real difference: bench/parameters.md).
  double rephase_periods = 1.0;
  // The first beat (after the start, or a reset) waits until the tempo hypothesis holds this share of
  // the posterior, or meter_change_s has passed: committed from the prior's spread, the first beats
  // land at any tempo, and the level they fix takes seconds to mend (chosen by cross-validation, see
  // bench/rhythm_model_experiments.md).
  double first_beat_mass = 0.95;
  // What the bar pointer hears: the causal beat network's activations (rt/beat/beat_activation_model),
  // by default the built-in one where d2m has it; null: the rhythm model given to the tracker. The
  // network must outlive the tracker.
  const BeatNetwork* network = BeatNetwork::has_builtin() ? &BeatNetwork::builtin_live() : nullptr;
  // The activations' observation weight (space.observation_weight is the model's), chosen on the clips
  // outside gtzan (bench/beat_network_experiments.md).
  double network_weight = 0.5;
};

class OnlineBarTracker {
 public:
  explicit OnlineBarTracker(const OnlineBarConfig& config = {}, const RhythmModel& model = RhythmModel::builtin());

  // One hop of `hop` samples at sample_rate. Returns true and fills `beat` when a beat is committed in
  // this hop: beat->time_s is the predicted beat time (within the next hop), with beat_in_bar, bar and
  // meter. `tempo` (may be null) is filled, and *tempo_changed set, when the hypothesis changed level.
  // The hop is taken in and decided at the next call, when the hop before is decided: its work (the
  // features, the filter's step in slices) can be spread over the periods between by work(), so that
  // no one audio callback does all of it. Without work() the next call does it all; either way the
  // beats are the same.
  bool process(const float* hop_samples, MusicEvent* beat, MusicEvent* level_change = nullptr, bool* changed = nullptr);
  // Does the latest hop's work up to this share of it (0 to 1), as the next hop's samples arrive.
  void work(double fraction);
  // Forget the song: the next sound is heard as a new one (its tempo, phase and meter found afresh).
  void reset();
  // From the newest sample to the instant the newest decided feature frame describes (its hop waits one
  // hop to be decided).
  int latency_samples() const { return flux_.latency_samples() + cfg_.hop; }
  // The constant-Q magnitudes' latency, in input samples (the transform runs at half the rate, and on
  // the hop before the newest).
  int intensity_latency_samples() const { return 2 * cq_.latency_samples() + cfg_.hop; }
  double bpm() const { return bpm_; }
  // How far ahead of the present its committed beats have been, on average (0 to one hop: a beat is
  // committed when it is due within the next hop, and never for a time already past). Data-dependent,
  // so the tracker measures and reports it rather than declaring a constant.
  double mean_lead_s() const { return committed_ ? lead_sum_s_ / static_cast<double>(committed_) : 0.0; }
  int meter() const { return meter_; }
  // Changes of tempo octave (a period outside the current hypothesis took over), and of meter.
  int level_changes() const { return level_changes_; }
  int meter_changes() const { return meter_changes_; }
  std::int64_t samples_seen() const { return samples_; }
  // The constant-Q magnitudes of the latest hop (onset_cq_config() at half the input rate: semitones from
  // C2), for live intensity.
  const float* magnitudes() const { return mags_.data(); }
  int bins() const { return cq_.bins(); }

 private:
  double frame_time(std::int64_t frame) const;
  static constexpr int kTempoLevel = 1, kMeter = 2;
  int update_hypothesis(double hop_s);  // which of the two changed
  void run_stage();
  static constexpr int kIdle = -1, kFiltered = -2;  // stage_: no hop waiting; its filter step done

  OnlineBarConfig cfg_;
  const RhythmModel& model_;  // the rhythm model, or with a network the activations' structure
  BandFlux flux_;
  BarPointerSpace space_;
  BarPointerFilter filter_;
  HalfbandDecimator half_;
  ConstantQ cq_;
  std::vector<float> half_hop_, mags_;
  std::vector<float> pending_;  // the hop taken in by the latest process()
  std::optional<BeatNetworkStream> network_;
  std::vector<float> network_ll_;  // the activations as log-likelihoods of the structure's classes
  float activation_[BeatNetwork::kOutputs] = {1, 0, 0};
  FluxFrame frame_features_{};
  int stage_ = kIdle;           // its next stage of work (run_stage)
  bool filtering_ = false;      // it is heard: the filter steps on it
  std::vector<double> period_mass_;  // posterior per period, meters summed
  std::vector<double> meter_mass_;   // per meter of the model, within the hypothesis
  std::vector<double> hist_;         // posterior per frames-to-next-beat, and the same per beat in bar
  std::vector<double> bib_hist_;
  int lead_ = 0, max_beats_ = 1;
  std::int64_t samples_ = 0, frame_ = -1;
  bool heard_ = false;
  int period_ = 0;        // the hypothesis: period in frames (0: none yet) and meter
  int meter_ = 0;
  int rival_period_ = 0;  // a hypothesis outside the current one that holds more of the posterior
  double rival_s_ = 0;
  double hypothesis_mass_ = 0;  // the posterior's share in the tempo hypothesis (update_hypothesis)
  double started_s_ = 0;        // when the tracker last started (construction or reset), in seconds
  int rival_meter_ = 0;
  double rival_meter_s_ = 0;
  int level_changes_ = 0, meter_changes_ = 0;
  double bpm_ = 0;
  double last_beat_s_ = -1e9, next_beat_s_ = -1, disagree_s_ = 0;
  double lead_sum_s_ = 0;  // over the whole run (reset() keeps it)
  std::int64_t committed_ = 0;
  std::int32_t bar_ = 0;
};

}  // namespace d2m
