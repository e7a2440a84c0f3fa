#pragma once
// BVH that importers read alike. Read against three.js's BVHLoader (it adds a joint's OFFSET to its
// position channels) and Blender's importer (it takes the root's position channels as absolute), the
// same file can stand in two places; written this way it cannot:
//  - every joint that keeps position channels has OFFSET 0 0 0, and its channels hold its whole local
//    position (so "offset + channels" and "channels" agree); the root always keeps them;
//  - position channels that never change (other than the root's) are folded into the OFFSET;
//  - three rotation channels per joint, in the source's order where it had three (ZXY otherwise);
//  - names made only of letters, digits and underscores, and unique (three.js's track binding and
//    Blender's bone names take no spaces, dots, colons, brackets or quotes);
//  - optionally in metres or centimetres, and resampled to another frame rate.
// A clip with no frames is refused: a 0-frame BVH breaks importers.
#include <string>

#include "motion_clip.hpp"

namespace d2m {

struct BvhExportOptions {
  enum class Units { source, metres, centimetres };
  Units units = Units::source;
  double fps = 0;  // 0: the clip's own rate
};

// The scale from the skeleton's units to `units` (a rig taller than 5 units is taken to be in cm).
double export_scale(const Skeleton& s, BvhExportOptions::Units units);

// `keep_positions[j]`: joint j keeps position channels (the root always does).
Skeleton export_skeleton(const Skeleton& s, const std::vector<bool>& keep_positions, double scale = 1.0);

// Throws InputError for a clip without frames.
MotionClip export_clip(const MotionClip& clip, const BvhExportOptions& options = {});

BvhExportOptions::Units parse_units(const std::string& s);  // "source", "m", "cm"; InputError otherwise

}  // namespace d2m
