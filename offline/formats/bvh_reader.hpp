#pragma once
// Reads BVH files of any skeleton: per-joint channel order, 3- or 6-channel joints, End Site,
// CRLF or LF, tabs, exponents. Every malformation is an InputError "file:line: what is wrong".
#include <string>
#include <string_view>

#include "rt/motion/motion_clip.hpp"

namespace d2m {

struct BvhLimits {
  int max_joints = 4096;
  long long max_values = 400'000'000;  // frames * channels; about 3 GiB of doubles
};

MotionClip read_bvh(std::string_view text, const std::string& source_name, const BvhLimits& limits = {});
// PATH.bvh, or PATH.bvh.gz (gzip-compressed, inflated up to 1 GiB).
MotionClip read_bvh_file(const std::string& path, const BvhLimits& limits = {});
bool is_bvh_path(const std::string& path);        // .bvh or .bvh.gz, any case
std::string bvh_clip_name(const std::string& path);  // "dir/60_01.bvh.gz" -> "60_01"

}  // namespace d2m
