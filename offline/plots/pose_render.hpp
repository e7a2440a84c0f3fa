#pragma once
// A software-drawn picture of a dance: a filmstrip of stick figures (front view) at given times, for
// machines with no display and for the demo's screenshot. The OpenGL viewer is the real way to watch.
#include <string>
#include <vector>

#include "rt/motion/motion_clip.hpp"

namespace d2m {

void render_filmstrip(const MotionClip& motion, const std::vector<double>& times, const std::string& png_path);

}  // namespace d2m
