// libFuzzer target: any byte string given to the BVH reader parses or raises InputError, nothing else,
// under the reader's production limits.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "offline/formats/bvh_reader.hpp"
#include "rt/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The production limits: what a header may claim is bounded by the bytes that follow it, so they are
  // safe to fuzz under the fuzzer's memory limit.
  try {
    auto clip = d2m::read_bvh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bvh");
    (void)clip;
  } catch (const d2m::InputError&) {
  }
  return 0;
}
