#pragma once
// The running executable (/proc/self/exe): what the files that travel beside it are found by (the FFmpeg
// module, the default motion library, d2m and d2m-stage). Empty when it cannot be read.
#include <filesystem>
#include <vector>

namespace d2m {

std::filesystem::path executable_path();

// Where d2m's shipped data (motions/...) is looked for, in order: `data/` beside the executable (the build
// tree, where CMake copies it), `../share/d2m` from it (an install, wherever its prefix was moved), then the
// source tree's `data/` the build was made from. A copied or installed d2m thus finds its own data first.
std::vector<std::filesystem::path> data_dirs();
// Where the loadable modules (d2m_ffmpeg.so) are looked for: beside the executable (the build tree), then
// the install's library folder relative to it (`../lib/d2m`, or the LIBDIR the install was configured with).
std::vector<std::filesystem::path> module_dirs();

}  // namespace d2m
