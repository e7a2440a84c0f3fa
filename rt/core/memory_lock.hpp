#pragma once
// Locks the process's memory into RAM before the audio callback starts, as JACK clients do: a page the
// callback touches that has been swapped out or never read in (a page of the program itself, first run at
// 0.5 s into a song) is a disk read inside the callback, and one such major fault took a fifth of a
// 64-frame period. Locking is done only where it cannot make a later allocation fail: with an unlimited
// RLIMIT_MEMLOCK, or with the privilege to exceed it; otherwise nothing is locked and the reason is given.
#include <string>

namespace d2m {

struct MemoryLock {
  bool locked = false;
  std::string detail;  // "memory locked" or why it was not
};

MemoryLock lock_process_memory();

}  // namespace d2m
