#pragma once
// The observation model of the bar-pointer tracker (after Krebs, Böck & Widmer, "Rhythmic pattern
// modeling for beat and downbeat tracking in musical audio", ISMIR 2013): how the band-flux
// features (rt/beat/band_flux.hpp) are distributed at each position within a beat, for each beat of
// the bar. A beat is cut into `cells` equal parts; each (beat kind, cell) has a Gaussian mixture over
// the features, learned from annotated music (offline/music/rhythm_training). Each meter the model knows
// maps its beats to kinds, one per beat (4/4's backbeat differs from its downbeat); the tracker
// considers exactly the meters its model has.
//
// The model d2m ships was trained on every annotated clip of the reference set; bench/beat_accuracy.sh
// reports the cross-validated figures (each fold decoded with a model trained without it).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "band_flux.hpp"

namespace d2m {

class RhythmModel {
 public:
  static constexpr int kDim = kFluxBands;
  static constexpr int kCov = kDim * (kDim + 1) / 2;  // the covariance's upper triangle, row by row
  struct Component {
    float weight;
    float mean[kDim];
    float cov[kCov];
  };
  struct Meter {
    int beats;               // per bar
    std::vector<int> kinds;  // per beat of the bar
  };

  RhythmModel() = default;
  RhythmModel(int cells, int components, std::vector<Meter> meters, std::vector<Component> parameters);
  // The model built into d2m.
  static const RhythmModel& builtin();
  // The text form written by to_text(). Throws InputError, naming `where` and the line, when malformed.
  static RhythmModel parse(const std::string& text, const std::string& where);
  static RhythmModel load(const std::string& path);
  std::string to_text() const;

  int cells() const { return cells_; }
  // Seconds to add to a decoded beat so that it sits on the onset it hears: the annotations a model
  // learns from may mark note-ons that sound later (sampled instruments speak 6-17 ms after theirs), so
  // training measures the model on clicks and stores the median offset.
  double offset_s() const { return offset_s_; }
  void set_offset_s(double s) { offset_s_ = s; }
  int components() const { return components_; }
  int kinds() const { return kinds_; }
  const std::vector<Meter>& meters() const { return meters_; }
  // Observation classes: kind * cells + cell.
  int classes() const { return kinds_ * cells_; }
  // Log-likelihood of `f` under each class, into out[classes()]. Allocates nothing.
  void log_likelihoods(const FluxFrame& f, float* out) const;
  const std::vector<Component>& parameters() const { return params_; }
  // The beat-level part (optional): how much the chord changes from one beat to the next, as the cosine
  // distance d between the two beats' mean chroma. Chords change at bar lines far more than within bars,
  // at whatever tempo, so this tells a downbeat from beat 3 where onsets cannot. Per kind, and over
  // every beat (the background), the share of beats in each of kChangeBins equal bins of log(d + 0.001),
  // counted from annotated music with one added to every bin: a beat of kind k adds log(share_k /
  // background share) of its bin to a path (interpolated between the bins' centres, so that a slightly
  // different encoding of the same song moves it a little, not a bin), the evidence for its kind against
  // any beat's. A histogram rather than a fitted curve: a change unlike those heard in training (the
  // identical beats of a click track, say) then weighs next to nothing, not what a curve's far tail says.
  static constexpr int kChangeBins = 12;
  // Where d falls, in bins: bin b spans [b, b + 1).
  static double change_position(double distance) {
    const double y = std::log(distance + 1e-3), lo = std::log(1e-3), hi = std::log(1 + 1e-3);
    return std::clamp((y - lo) / (hi - lo) * kChangeBins, 0.0, kChangeBins - 1e-9);
  }
  static int change_bin(double distance) { return static_cast<int>(change_position(distance)); }
  // The log ratio at a position, linear between the bins' centres (flat beyond the outer ones).
  double beat_change_log_ratio_at(int kind, double position) const {
    const double x = std::clamp(position - 0.5, 0.0, kChangeBins - 1.0);
    const int b = std::min(static_cast<int>(x), kChangeBins - 2);
    const double w = x - b;
    return (1 - w) * beat_change_log_ratio(kind, b) + w * beat_change_log_ratio(kind, b + 1);
  }
  bool has_beat_change() const { return !beat_change_.empty(); }
  // Shares per kind, then the background's: (kinds() + 1) x kChangeBins.
  const std::vector<float>& beat_change() const { return beat_change_; }
  void set_beat_change(std::vector<float> shares);
  float beat_change_log_ratio(int kind, int bin) const { return change_llr_[static_cast<size_t>(kind * kChangeBins + bin)]; }
  static bool positive_definite(const float* cov_upper_triangle);

 private:
  void prepare();
  int cells_ = 0, components_ = 0, kinds_ = 0;
  double offset_s_ = 0;
  std::vector<Meter> meters_;
  std::vector<Component> params_;  // [kind][cell][component]
  std::vector<float> beat_change_, change_llr_;  // the shares, and per kind and bin the log ratio
  // What log_likelihoods reads: per component slot, rows of kSoaRows numbers (the mean, the log weight
  // less log|2 pi C| / 2, the inverse covariance's upper triangle), each row over the classes.
  static constexpr int kSoaRows = kDim + 1 + kCov;
  std::vector<float> soa_;
};

}  // namespace d2m
