#pragma once
// Where motion comes from: BVH files and folders given by the user (with fps overrides and a
// manifest), an existing .d2mdb, the default library of real capture, or the built-in procedural dancer.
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

// The default library: CMU salsa capture shipped in data/motions/cmu-salsa, found in the data folders
// (rt/core/executable_path.hpp: beside the d2m binary, where the build copies it; in an install's
// share/d2m; in the source tree).
std::optional<std::string> default_library_dir();

// `spec` is a .d2mdb file, a BVH folder or file, "builtin" (the procedural dancer), or empty or "default": the
// default library (the built-in dancer, with a note, if it is missing).
MotionDatabase open_motion_library(const std::string& spec, std::optional<double> fps = {});

// For "builtin" and the default library: the .d2mdb that open_motion_library keeps in the user's cache for
// this binary, if there is one (a web server hands it to its job processes instead of writing a copy).
std::optional<std::string> cached_library_file(const std::string& spec);

}  // namespace d2m
