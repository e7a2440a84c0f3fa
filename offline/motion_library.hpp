#pragma once
// Where motion comes from: BVH files and folders given by the user (with fps overrides and a
// manifest), an existing .d2mdb, or the built-in procedural dancer.
#include <optional>
#include <string>
#include <vector>

#include "motion_db_builder.hpp"

namespace d2m {

struct LibrarySources {
  std::vector<std::string> paths;  // BVH files and folders (searched recursively for *.bvh)
  std::optional<double> fps;       // overrides every clip's header rate
  std::optional<std::string> manifest;  // explicit manifest; otherwise d2m-manifest.json beside the clips
};

// Reads and prepares clips (true frame rate applied, excluded takes left out), sorted by name.
std::vector<ClipInput> load_clips(const LibrarySources& src);

// The built-in dancer's clips, written with the BVH writer and read back like any capture.
std::vector<ClipInput> builtin_clips();
MotionDatabase builtin_motion_db();

// `spec` is a .d2mdb file, a BVH folder or file; empty means the built-in library.
MotionDatabase open_motion_library(const std::string& spec, std::optional<double> fps = {});

}  // namespace d2m
