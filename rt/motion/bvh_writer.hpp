#pragma once
// Writes any skeleton and its motion as BVH, readable by Blender and other BVH tools.
#include <iosfwd>
#include <string>

#include "motion_clip.hpp"

namespace d2m {

// Values are printed with 6 decimals, so a file read and written again keeps its print precision.
void write_bvh(std::ostream& out, const MotionClip& clip);
void write_bvh_file(const std::string& path, const MotionClip& clip);  // atomic
std::string bvh_string(const MotionClip& clip);

}  // namespace d2m
