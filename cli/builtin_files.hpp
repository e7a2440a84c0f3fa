#pragma once
// What d2m builtin-library and d2m demo both write.
#include <string>

namespace d2m::cli {

// Creates the folder (and its parents) or throws InputError.
void ensure_dir(const std::string& dir);
// Writes the built-in clips as BVH, their database, and (with `plot`) a motion plot of the first clip.
void write_builtin(const std::string& dir, bool plot);

}  // namespace d2m::cli
