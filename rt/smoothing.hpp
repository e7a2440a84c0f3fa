#pragma once
// Gaussian smoothing of a sampled curve, renormalised at the edges (no padding artefacts).
#include <vector>

namespace d2m {

std::vector<double> gaussian_smooth(const std::vector<double>& x, double sigma_samples);

}  // namespace d2m
