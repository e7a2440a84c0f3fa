#pragma once
// The paper's Fig. 1 for one clip: the Weight Effort W(f), the keyframes at its minima, and the
// motion intensity between keyframes, as a PNG.
#include <string>

#include "offline/motion/motion_analysis.hpp"

namespace d2m {

void plot_motion_analysis(const MotionAnalysis& a, double fps, const std::string& title, const std::string& png_path);

}  // namespace d2m
