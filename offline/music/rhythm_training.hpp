#pragma once
// Learns the rhythm model (rt/beat/rhythm_model.hpp) from annotated music: each feature frame of a clip
// is placed at its cell within its annotated beat, and each (beat kind, cell) gets a Gaussian mixture
// fitted by expectation-maximisation. `d2m rhythm-model train` runs it; bench/beat_accuracy.sh trains
// one model per cross-validation fold with it.
#include <string>
#include <vector>

#include "bar_beat_tracker.hpp"

namespace d2m {

struct AnnotatedBeat {
  double time_s;
  int position;  // in the bar, 1 = downbeat
};

// Reads `time<TAB>position` lines (the .beats files of ../shared/data/audio); a line with only a time
// has position 0 (unknown: an ordinary beat). Throws InputError naming the line.
std::vector<AnnotatedBeat> read_annotated_beats(const std::string& path);

struct TrainingClip {
  FluxFeatures features;
  std::vector<AnnotatedBeat> beats;
};

struct RhythmTraining {
  int cells = 16;       // per beat
  int components = 4;   // Gaussians per cell
  // Beats per bar the model knows. 2 (6/8 felt in 2, from the generated songs in six) is left out by
  // default: with it, 4/4 songs were taken at 1.5 times their period (bench/parameters.md).
  std::vector<int> meters = {3, 4};
  // A meter is modelled (a kind per beat) when the clips hold at least this many of its bars.
  int min_bars = 100;
  // Learn the beat-level chord change too (RhythmModel::beat_change). Off by default: the built-in model
  // does not have it yet (bench/beat_accuracy.sh measures both).
  bool beat_change = false;
};

RhythmModel train_rhythm_model(const std::vector<TrainingClip>& clips, const RhythmTraining& how = {});

}  // namespace d2m
