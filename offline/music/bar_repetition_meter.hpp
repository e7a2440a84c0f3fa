#pragma once
// The meter a song repeats in. Music repeats itself bar by bar: a beat's chords and onset pattern come
// back one bar later, two bars later, four bars later, and less so at lags that are not whole bars.
// Described beat by beat (its mean chroma, and its low and high band flux in four quarters of the beat),
// each candidate bar length m scores the mean similarity of beats a multiple of m apart less that of
// beats any other lag apart (lags up to 24 beats): a song in 4/4 is alike at 4, 8, 12 ... beats and
// much less at 3, 6, 9, 15 ..., so 4 scores high and 3 low. Song-level evidence the bar pointer's
// frame-level model lacks: its patterns tell a backbeat from a downbeat within a bar, not which bar
// length the whole song keeps (on metal at 180 bpm and more it decoded 4/4 songs as 3/4).
// No threshold: the candidate with the highest score wins.
#include <vector>

#include "offline/music/bar_beat_tracker.hpp"

namespace d2m {

struct MeterScores {
  std::vector<int> meters;      // beats per bar
  std::vector<double> scores;   // per meter: mean similarity at its whole bars less that at other lags
  int best = 0;                 // the meter with the highest score; 0 when the song is too short to say
};

// `beats` in seconds: 64 of them at least, else no answer (best 0).
MeterScores bar_repetition_meter(const FluxFeatures& features, const std::vector<double>& beats, const std::vector<int>& meters);

}  // namespace d2m
