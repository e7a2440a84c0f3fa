#pragma once
// Full-song structure (paper section 3.1, eqs. 3-6), on beat-synchronous constant-Q frames:
// a timbre-robust distance between two frames (autocorrelation over notes of their absolute difference,
// weighted low at the harmonic intervals 0, 12, 19, 24 and 29 semitones), the similarity matrix, its
// time-lag matrix, erosion then dilation along time, a threshold, repeated phrases, and segments
// labelled by repetition (A, B, A ...).
#include <string>
#include <vector>

namespace d2m {

// d_ij = W . R_ij for two frames of `bins` values each (each frame normalised to unit length first).
double timbre_robust_distance(const float* x, const float* y, int bins);

struct StructureParams {
  int min_lag = 8;          // beats: a repeat starts at least two bars later
  int lag_multiple = 4;     // beats: phrases repeat a whole number of bars later (0: any lag)
  int morph_length = 4;     // beats: erosion/dilation width along time
  int min_run = 8;          // beats: shortest repeated phrase
  double threshold_quantile = 0.85;  // of the filtered time-lag matrix
  int min_segment = 4;      // beats: boundaries closer than this merge
  double match_fraction = 0.7;  // of a segment's beats a repetition must cover to give it the same label
};

struct Repetition {
  int start, end;  // beats [start, end) repeat ...
  int lag;         // ... the beats lag earlier
};

struct StructureResult {
  int frames = 0;
  // S = 1 / (d + eps), scaled to [0, 1]; symmetric.
  float similarity_at(int i, int j) const { return j <= i ? similarity[tri(i, j)] : similarity[tri(j, i)]; }
  // d / eps, back from S: a distance in units of eps, for comparisons within one song.
  double distance_at(int i, int j) const { return 1.0 / static_cast<double>(similarity_at(i, j)) - 1.0; }
  // The time-lag matrix T(i, l) = S(i, i - l), for lags l <= i (0 above).
  float time_lag_at(int i, int l) const { return l <= i ? similarity[tri(i, i - l)] : 0.0f; }
  // T after erosion and dilation along time (morph_half beats either side) at lags first..first+count-1:
  // out[b][k] is T at (first + b + k, first + b), empty for a lag outside 0..frames-1. Computed from the
  // similarity at each call, several lags at once since they share the rows they are read from.
  void filtered_lags(int first, int count, std::vector<float>* out, std::vector<float>& scratch) const;
  int morph_half = 0;
  // Lower triangles, packed (an hour of beats would not fit as full squares): row i holds i + 1 values.
  static size_t tri(int i, int j) { return static_cast<size_t>(i) * (static_cast<size_t>(i) + 1) / 2 + static_cast<size_t>(j); }
  std::vector<float> similarity;  // S(i, j), j <= i
  std::vector<Repetition> repetitions;
  struct Segment {
    int start, end;  // beats
    std::string label;
  };
  std::vector<Segment> segments;
};

// "A" ... "Z", then "A1" ...: the letters segment labels use.
std::string segment_label(int index);

// `frames` is frames x bins, row-major.
StructureResult analyze_structure(const std::vector<float>& frames, int bins, const StructureParams& params = {});

}  // namespace d2m
