// open_with_ffmpeg() through the decoder module, loaded once, on first use, and never unloaded (its
// decoders' code must outlive them). Looked for beside the running executable, then in the install's library
// folder relative to it (rt/core/executable_path.hpp), then where the build put it (tests and benches run
// from their own folders of the build tree).
#include <dlfcn.h>
#include <unistd.h>

#include <mutex>
#include <string>
#include <vector>

#include "decoded_audio.hpp"
#include "rt/core/executable_path.hpp"

#ifndef D2M_FFMPEG_MODULE
#define D2M_FFMPEG_MODULE ""
#endif

namespace d2m {

namespace {
using OpenFn = DecodedAudio* (*)(const std::string&);

// The entry point, or null with the reason.
OpenFn load(std::string& why) {
  static std::once_flag once;
  static OpenFn fn = nullptr;
  static std::string error;
  std::call_once(once, [] {
    std::vector<std::string> paths;
    for (const auto& dir : module_dirs()) paths.push_back((dir / "d2m_ffmpeg.so").string());
    paths.emplace_back(D2M_FFMPEG_MODULE);
    for (const std::string& path : paths) {
      if (path.empty() || path == "d2m_ffmpeg.so" || access(path.c_str(), R_OK) != 0) continue;
      void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!h) {
        error = dlerror();
        continue;
      }
      if ((fn = reinterpret_cast<OpenFn>(dlsym(h, "d2m_ffmpeg_open")))) return;
      error = path + " has no d2m_ffmpeg_open";
    }
    if (error.empty()) error = "d2m_ffmpeg.so is neither beside the d2m executable nor in its install's lib/d2m";
  });
  why = error;
  return fn;
}
}  // namespace

std::unique_ptr<DecodedAudio> open_with_ffmpeg(const std::string& path, std::string* unavailable) {
  std::string why;
  const OpenFn open = load(why);
  if (!open) {
    if (unavailable) *unavailable = why;
    return nullptr;
  }
  return std::unique_ptr<DecodedAudio>(open(path));
}

}  // namespace d2m
