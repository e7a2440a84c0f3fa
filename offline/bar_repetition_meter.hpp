#pragma once
// The meter a song repeats in. Music repeats itself bar by bar: a beat's chords and onset pattern come
// back one bar later, two bars later, four bars later. Described beat by beat (its mean chroma, and its
// low and high band flux in four quarters of the beat), a song in 4/4 is more alike at lags of 4, 8 and
// 16 beats than at 3 and 6, and a waltz the other way round. This is song-level evidence the bar
// pointer's frame-level model lacks: its patterns tell a backbeat from a downbeat within a bar, not
// which bar length the whole song keeps; on metal at 180 bpm and more it decoded 4/4 songs as 3/4.
// No threshold: the meter whose lags are most alike wins.
#include <vector>

#include "offline/bar_beat_tracker.hpp"

namespace d2m {

struct MeterScores {
  std::vector<int> meters;      // beats per bar
  std::vector<double> scores;   // per meter: mean similarity at 1, 2 and 4 bars (the lags no other meter's bars share)
  int best = 0;                 // the meter with the highest score; 0 when the song is too short to say
};

// `beats` in seconds: 16 bars of the longest meter at least, else no answer (best 0).
MeterScores bar_repetition_meter(const FluxFeatures& features, const std::vector<double>& beats, const std::vector<int>& meters);

}  // namespace d2m
