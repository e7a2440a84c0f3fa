#include "memory_lock.hpp"

#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace d2m {

MemoryLock lock_process_memory() {
  MemoryLock r;
  rlimit lim{};
  if (getrlimit(RLIMIT_MEMLOCK, &lim) != 0) {
    r.detail = std::string("memory not locked: RLIMIT_MEMLOCK unreadable: ") + std::strerror(errno);
    return r;
  }
  // MCL_FUTURE under a finite limit would turn the first allocation past it into a failure; root is not
  // held to the limit.
  if (lim.rlim_cur != RLIM_INFINITY && geteuid() != 0) {
    r.detail = "memory not locked: RLIMIT_MEMLOCK is " + std::to_string(lim.rlim_cur / 1024) +
               " KiB (an unlimited memlock, as JACK's realtime setup gives, lets d2m lock it)";
    return r;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    r.detail = std::string("memory not locked: ") + std::strerror(errno);
    return r;
  }
  r.locked = true;
  r.detail = "memory locked";
  return r;
}

}  // namespace d2m
