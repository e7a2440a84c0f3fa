#pragma once
// The engine's clock: CLOCK_MONOTONIC_RAW in microseconds, which is also Ableton Link's clock on Linux.
// Not CLOCK_MONOTONIC (older JACK2 releases' clock): NTP slews that one, so the two part by whatever NTP has
// corrected since boot, which can be tens or hundreds of milliseconds.
#include <time.h>

#include <cstdint>

namespace d2m {

// Through the vDSO: no system call, safe in an audio callback.
inline std::int64_t raw_clock_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC_RAW, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

}  // namespace d2m
