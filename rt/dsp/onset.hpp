#pragma once
// The onset component of paper eq. 7, frame by frame:
//   d(t,k) = max(X(t,k), X(t+1,k)) - PrevPow   if min(X(t,k), X(t+1,k)) >= PrevPow, else 0,
//   PrevPow = max(X(t-1,k), X(t-1,k-1), X(t-1,k+1)),   D(t) = sum_k d(t,k).
// X is log-compressed CQT magnitude (log(1 + 1000|c|)), so that quiet instruments' onsets count: with
// raw magnitudes a loud kick drum on beats 1 and 3 halved the demo song's tempo (bench/parameters.md).
// Needs X(t+1): D(t) is known one frame after X(t) arrives, a latency of one hop.
#include <vector>

#include "constant_q.hpp"

namespace d2m {

// The constant-Q transform onsets are computed on: semitone bins C2-C8 (wider than the paper's C3-C6,
// which misses kick drums and hi-hats), short windows (at most 46 ms at 22.05 kHz, or bass notes
// announce their onsets 130 ms early), 256-sample hops. Offline and live use the same one.
ConstantQConfig onset_cq_config(double sample_rate = 22050.0, int hop = 256);

class OnsetDetector {
 public:
  explicit OnsetDetector(int bins);
  // Feeds X(t+1) (raw magnitudes); returns D(t) for the previous frame (0 until three frames were seen).
  float push(const float* magnitudes);
  void reset();
  static float compress(float magnitude);

 private:
  int bins_;
  std::vector<float> prev_, cur_, next_;  // X(t-1), X(t), X(t+1)
  int seen_ = 0;
};

}  // namespace d2m
