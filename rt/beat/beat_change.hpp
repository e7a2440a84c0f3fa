#pragma once
// The beat-level evidence of the rhythm model (RhythmModel::beat_change): how much the chord changes from
// one beat to the next. A beat of period p that ends now is the last p frames; the beat before it, the p
// frames before those. Running chroma sums over a ring of two longest beats give both for every period
// at once, a frame at a time, for the Viterbi and the live filter alike.
//
// Allocated at construction; push() allocates nothing and does a fixed amount of work.
#include <vector>

#include "rhythm_model.hpp"

namespace d2m {

class BeatChange {
 public:
  // The model must outlive this.
  BeatChange(const RhythmModel& model, int min_period, int max_period);
  void reset();
  // The chroma of the newest frame (BandFlux::chroma()).
  void push(const Chroma& chroma);
  // What a beat of this kind and period, ending with the newest frame, adds to a path's log probability
  // (RhythmModel::beat_change_log_ratio_at its distance). Nothing (0) while the beat before it reaches back
  // before the first frame, or where either beat holds no chroma, or for a model without the part.
  double log_ratio(int kind, int period) const { return ratio_[static_cast<size_t>(kind) * stride_ + static_cast<size_t>(period)]; }
  // The measure the model is trained on: the distance between the chroma summed over a beat (`end` -
  // `mid`, running sums of 12) and over the one before it (`mid` - `start`); NaN when either holds none.
  static double distance_of_sums(const double* end, const double* mid, const double* start);

 private:
  const RhythmModel& model_;
  int pmin_, pmax_;
  size_t stride_, mask_;
  long frames_ = 0;
  std::vector<double> sums_;   // the ring, 12 per frame
  std::vector<double> ratio_;  // per kind and period (kinds x stride_)
};

}  // namespace d2m
