// rt/core/memory_lock: the process's pages are held in RAM when that is safe, and the reason is given
// when it is not.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "rt/core/memory_lock.hpp"

// The sanitizers' runtimes answer mlockall with success and lock nothing (mapping terabytes of shadow
// and then locking it would hang the kernel), so there is nothing resident to check under them.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define D2M_MLOCK_IS_A_NO_OP 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define D2M_MLOCK_IS_A_NO_OP 1
#endif
#endif

namespace d2m {
namespace {

long locked_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmLck:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

bool may_lock() {
  rlimit lim{};
  return getrlimit(RLIMIT_MEMLOCK, &lim) == 0 && (lim.rlim_cur == RLIM_INFINITY || geteuid() == 0);
}

// Locked means what is mapped now is resident, and so is what is mapped later (the callback's buffers
// made after the lock, a thread's stack): a block allocated afterwards has its pages before it is touched.
TEST(MemoryLock, LocksWhatIsMappedNowAndLater) {
  if (!may_lock()) GTEST_SKIP() << "neither root nor an unlimited RLIMIT_MEMLOCK here; the refusal is tested below";
#ifdef D2M_MLOCK_IS_A_NO_OP
  GTEST_SKIP() << "under a sanitizer mlockall locks nothing";
#endif
  const MemoryLock lock = lock_process_memory();
  ASSERT_TRUE(lock.locked) << lock.detail;
  EXPECT_GT(locked_kib(), 0);
  const std::size_t bytes = std::size_t{8} << 20;
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(p, MAP_FAILED);
  std::vector<unsigned char> resident(bytes / static_cast<std::size_t>(sysconf(_SC_PAGESIZE)));
  ASSERT_EQ(mincore(p, bytes, resident.data()), 0);
  std::size_t in_ram = 0;
  for (unsigned char r : resident) in_ram += r & 1;
  EXPECT_EQ(in_ram, resident.size()) << "an untouched block mapped after the lock should be resident";
  munmap(p, bytes);
  munlockall();
}

// A user held to a finite limit is not locked (a later allocation past the limit would fail), and is told
// which limit to raise. Run as another user in a child, since root is not held to the limit.
TEST(MemoryLock, AFiniteLimitIsLeftAloneWithItsReason) {
  if (geteuid() != 0) {
    rlimit lim{};
    ASSERT_EQ(getrlimit(RLIMIT_MEMLOCK, &lim), 0);
    if (lim.rlim_cur == RLIM_INFINITY) GTEST_SKIP() << "this user may lock without limit; the refusal needs root to drop to a limited user";
    const MemoryLock lock = lock_process_memory();
    EXPECT_FALSE(lock.locked);
    EXPECT_NE(lock.detail.find("RLIMIT_MEMLOCK"), std::string::npos) << lock.detail;
    return;
  }
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    rlimit lim{64 << 10, 64 << 10};
    if (setrlimit(RLIMIT_MEMLOCK, &lim) != 0 || setgid(65534) != 0 || setuid(65534) != 0) _exit(3);
    const MemoryLock lock = lock_process_memory();
    if (lock.locked) _exit(4);
    if (lock.detail.find("RLIMIT_MEMLOCK is 64 KiB") == std::string::npos) _exit(5);
    _exit(locked_kib() <= 0 ? 0 : 6);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "3: could not become a limited user; 4: locked anyway; 5: wrong reason; 6: pages locked";
}

}  // namespace
}  // namespace d2m
