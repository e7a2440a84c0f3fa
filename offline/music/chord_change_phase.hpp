#pragma once
// Which beat of the bar opens it: the one where the chords change most. Harmony moves at bar lines far
// more than within bars, in every style that has chords, whatever the drums do; averaged over the whole
// song, the beat of the bar with the largest change from the beat before (the cosine distance between
// the two beats' chroma, as Davies & Plumbley 2006 do with spectra) is the downbeat. Song-level
// evidence: it keeps one bar phase for the whole song. Cross-validated on the reference clips it placed
// the bar lines better than the bar pointer's own phase, whose frame patterns mistake a kick on 2 and 4
// for one on 1 and 3 (bench/rhythm_model_experiments.md).
#include <vector>

#include "offline/music/bar_beat_tracker.hpp"

namespace d2m {

// The phase p in [0, meter) such that beats p, p + meter, ... are downbeats; -1 when fewer than two
// bars have chroma. `features` needs its chroma; `beats` in seconds.
int chord_change_phase(const FluxFeatures& features, const std::vector<double>& beats, int meter);

}  // namespace d2m
