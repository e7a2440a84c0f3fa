#pragma once
// The running executable (/proc/self/exe): what the files that travel beside it are found by (the FFmpeg
// module, the default motion library, d2m and d2m-stage). Empty when it cannot be read.
#include <filesystem>

namespace d2m {

std::filesystem::path executable_path();

}  // namespace d2m
