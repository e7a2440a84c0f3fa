#pragma once
// An allocator for the few buffers of megabytes that the analysis fills as it goes (the beat path's
// back pointers, a byte per beat start per frame, reserved for the song): each fresh page touched
// one at a time costs a page fault, about 8 µs on a virtual machine, and a 90-s song's back pointers took
// 900 of them. Blocks of at least kMinBytes are mapped with all their pages at once (MAP_POPULATE: one
// call, no fault per page); smaller blocks come from operator new.
#include <sys/mman.h>

#include <cstddef>
#include <limits>
#include <new>

namespace d2m {

template <class T>
class PrefaultedAllocator {
 public:
  using value_type = T;
  static constexpr std::size_t kMinBytes = std::size_t{256} << 10;

  PrefaultedAllocator() = default;
  template <class U>
  PrefaultedAllocator(const PrefaultedAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_alloc();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kMinBytes) return static_cast<T*>(::operator new(bytes));
    void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kMinBytes) ::operator delete(p);
    else munmap(p, bytes);
  }

  template <class U>
  bool operator==(const PrefaultedAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace d2m
