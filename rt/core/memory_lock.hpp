#pragma once
// Locks the process's memory into RAM before the audio callback starts, as JACK clients do: otherwise a
// page the callback touches (of the program itself, or of a buffer) can be read from disk or first faulted
// in while it runs, a stall that takes a good part of a short period (bench/live_stream pacing counts
// them). Locking is done only where it cannot make a later allocation fail: with an unlimited
// RLIMIT_MEMLOCK, or with the privilege to exceed it; otherwise nothing is locked and the reason is given.
#include <string>

namespace d2m {

struct MemoryLock {
  bool locked = false;
  std::string detail;  // "memory locked" or why it was not
};

MemoryLock lock_process_memory();

}  // namespace d2m
