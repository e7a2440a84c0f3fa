#pragma once
// Gaussian smoothing of a sampled curve, renormalised at the edges (no padding artefacts), and the
// smoothstep ramp the foot locks fade their corrections with.
#include <algorithm>
#include <vector>

namespace d2m {

std::vector<double> gaussian_smooth(const std::vector<double>& x, double sigma_samples);

// 0 below 0, 1 above 1, 3x^2 - 2x^3 between: zero slope at both ends.
inline double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

}  // namespace d2m
