// libFuzzer target: any payload, sealed with a valid header and checksum so that the structural checks
// (not the CRC) meet it, loads as a motion database or raises InputError, nothing else.
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "rt/core/error.hpp"
#include "rt/motion/motion_db.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes("D2MMDB\r\n", 8);
  const std::uint32_t version = d2m::kMotionDbVersion, flags = 0, zero = 0;
  const std::uint64_t n = size;
  const auto crc = static_cast<std::uint32_t>(crc32(0L, data, static_cast<uInt>(size)));
  bytes.append(reinterpret_cast<const char*>(&version), 4);
  bytes.append(reinterpret_cast<const char*>(&flags), 4);
  bytes.append(reinterpret_cast<const char*>(&n), 8);
  bytes.append(reinterpret_cast<const char*>(&crc), 4);
  bytes.append(reinterpret_cast<const char*>(&zero), 4);
  bytes.append(reinterpret_cast<const char*>(data), size);
  try {
    const d2m::MotionDatabase db = d2m::deserialize_motion_db(bytes, "fuzz.d2mdb");
    (void)db;
  } catch (const d2m::InputError&) {
  }
  return 0;
}
