// libFuzzer target: any text read as a manifest gives a manifest or InputError, nothing else, and its
// rules (shell globs from the input) applied to clip names return.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "offline/motion/manifest.hpp"
#include "rt/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const d2m::Manifest m = d2m::parse_manifest(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    for (const char* name : {"60_01_scaled", "dataset-1_dance-short_normal_001", "", "a*b?[c]"}) (void)m.settings_for(name);
  } catch (const d2m::InputError&) {
  }
  return 0;
}
