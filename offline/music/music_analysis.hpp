#pragma once
// Full-song music analysis for the offline mode: beats and tempo, downbeats, repetition structure
// into labelled segments, and intensity (paper eq. 9) per segment and as a curve. One streaming read of
// the file feeds the beat tracker's features (decoded on a second thread as they come) and the analysis
// CQT, whose frames (46 ms, 37 bins: 11 MB an hour) are kept until the beats are known; no sample is kept.
#include <functional>
#include <string>
#include <vector>

#include "bar_beat_tracker.hpp"
#include "bar_structure.hpp"
#include "onset_curve.hpp"
#include "structure.hpp"

namespace d2m {

struct MusicSegment {
  double start_s, end_s;
  std::string label;
  double intensity_db;
};

struct MusicBar {
  double start_s;
  int label;    // bars with one label repeat one another
  int repeats;  // index of the earlier bar this one repeats, or -1
};

struct MusicAnalysis {
  double duration_s = 0;
  double sample_rate = 0;  // of the source file
  double tempo_bpm = 0;
  bool silent = false;
  std::vector<double> beats, downbeats;  // downbeats and meter from the same model as the beats
  std::vector<int> beat_in_bar;           // per beat, 1 = downbeat
  int meter = 0;                          // beats per bar of most bars
  std::vector<MusicSegment> segments;  // repeated phrases (sections), labels alike for repeats
  std::vector<MusicBar> bars;          // bar by bar, which repeats which
  double intensity_hop_s = 0;
  std::vector<double> intensity_curve;  // dB
  OnsetCurve onsets;                    // for figures; empty unless the caller fills it (onset_curve_of_file)
  StructureResult structure;            // for figures
  // The beat-synchronous frames the structure compared: per beat interval, the mean compressed CQT
  // (C3-C6, feature_bins values). Kept so that other structure methods can run on the same frames.
  std::vector<float> beat_features;
  int feature_bins = 0;
};

// Intensity of eq. 9: spectral peaks of a (mean) CQT vector, their level over C4-C6 in dB.
double peak_level_db(const float* magnitudes, int bins, int first_bin, int last_bin);

// The analysis CQT: C3-C6 semitones, long windows (neighbours 20 dB down), 46 ms hops at 5.5125 kHz.
ConstantQConfig analysis_cq_config();

// The longest song the full-song analysis takes. Its repetition structure compares every beat with
// every other, so time and memory grow with the square of the length (it keeps two triangles of
// beats x beats: an hour of 7,200 beats took 29 s and 355 MB), and ten hours would not fit in memory.
// Longer recordings: d2m live --file SONG --freewheel, which runs in bounded memory.
constexpr double kMaxSongSeconds = 3600.0;

// The bars of a bar structure found on `beats`, in seconds.
std::vector<MusicBar> bars_in_time(const BarStructure& bars, const std::vector<double>& beats);

// `progress` (may be empty) is called with 0..1. `tracker` is the beat tracker's configuration (its tempo
// range: --min-bpm / --max-bpm). Throws InputError for a file that does not open, is cut short, or is
// longer than kMaxSongSeconds.
MusicAnalysis analyze_music(const std::string& path, const std::function<void(double)>& progress = {}, const BarPointerConfig& tracker = {});

}  // namespace d2m
