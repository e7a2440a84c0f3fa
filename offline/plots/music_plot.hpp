#pragma once
// Figures of the music analysis: the paper's Fig. 2 (a) similarity matrix, (b) time-lag matrix,
// (c) after erosion and dilation, (d) extracted repetitions; and the onset component with the beats.
#include <string>

#include "offline/music/music_analysis.hpp"

namespace d2m {

// Writes similarity.png, time_lag.png, time_lag_filtered.png, repetitions.png and onsets.png into `dir`.
void plot_music_analysis(const MusicAnalysis& a, const std::string& dir);

}  // namespace d2m
