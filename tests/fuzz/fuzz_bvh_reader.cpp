// libFuzzer target: any byte string given to the BVH reader parses or raises InputError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "offline/bvh_reader.hpp"
#include "rt/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  d2m::BvhLimits limits;
  limits.max_joints = 256;
  limits.max_values = 1 << 20;  // keep allocations small enough for the fuzzer's memory limit
  try {
    auto clip = d2m::read_bvh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bvh", limits);
    (void)clip;
  } catch (const d2m::InputError&) {
  }
  return 0;
}
