#pragma once
// Repeats bar by bar. Real songs repeat in whole bars, and a repeat that varies (a fill, a changed last
// bar, a new instrument) still matches most of its bars one by one, where a repeat search along
// time-lag lines breaks at the first changed bar. A bar's distance to another is the mean eq. 5
// distance of their beats in order. Each bar's nearest earlier bar of the same length is either a
// repeat or a chance likeness, and the two kinds come apart in size: the cut between them is Otsu's
// on the song's own log distances, so it needs no threshold chosen on other songs (a rendered song
// repeats almost sample for sample, a recorded band does not, and a fixed threshold fits one or the
// other). The cut is never above kBarRepeatMaxCut times the median distance of all pairs of bars: a
// repeat is much nearer than a typical pair. That bound is what keeps Otsu, which always cuts, from
// calling the nearer half of a song's chance likenesses repeats where no bar repeats (bars of random
// spectra lie at least 0.6 of the median from their nearest, 25 to 200 bars). A repeating bar takes
// its nearest earlier bar's label.
// A timbre change can put a repeat of a whole phrase past the cut bar by bar; the time-lag matrix's
// line search (analyze_structure) still finds it, and gives the song's sections.
#include <vector>

#include "structure.hpp"

namespace d2m {

// Chosen by leave-one-clip-out cross-validation on the clips with repeated-bar truth
// (bench/structure_accuracy.sh), the value every fold chose.
constexpr double kBarRepeatMaxCut = 0.4;

struct BarStructure {
  struct Bar {
    int start, end;  // beat intervals [start, end)
    int repeats;     // the earlier bar this one repeats, or -1
    int label;       // bars with one label repeat one another
  };
  std::vector<Bar> bars;
};

// `beat_in_bar` has one entry per beat (1 opens a bar); `s` compares the beat intervals between them.
// Empty when there are fewer than two bars.
BarStructure find_bar_structure(const StructureResult& s, const std::vector<int>& beat_in_bar, double max_cut = kBarRepeatMaxCut);

// Otsu's cut of `values`: the split that maximises the variance between the two sides (the midpoint
// between the largest value below it and the smallest above). Needs two values; sorts them.
double otsu_cut(std::vector<double>& values);

}  // namespace d2m
