// rt/core/prefaulted_allocator: big blocks come mapped with their pages, small ones from operator new.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rt/core/prefaulted_allocator.hpp"

namespace d2m {
namespace {

// The decoder's back pointers come in megabytes and are filled a frame at a time: a block that size
// comes with its pages already there, so filling it faults no page in (one by one, 4 MB took about 1,000).
TEST(PrefaultedAllocator, BigBlocksFillWithoutPageFaultsAndSmallOnesWork) {
  const auto faults = [] {
    rusage u{};
    getrusage(RUSAGE_THREAD, &u);
    return u.ru_minflt;
  };
  const std::size_t n = std::size_t{4} << 20;
  std::vector<std::uint8_t, PrefaultedAllocator<std::uint8_t>> big;
  std::vector<std::uint8_t> plain;
  big.reserve(n);
  plain.reserve(n);
  long before = faults();
  for (std::size_t i = 0; i < n; ++i) big.push_back(static_cast<std::uint8_t>(i * 7));
  [[maybe_unused]] const long prefaulted = faults() - before;
  before = faults();
  for (std::size_t i = 0; i < n; ++i) plain.push_back(static_cast<std::uint8_t>(i * 7));
  [[maybe_unused]] const long one_by_one = faults() - before;
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)  // their shadow memory faults too
  EXPECT_LT(prefaulted, 50) << "page faults while filling 4 MB (" << one_by_one << " from operator new)";
#endif
  EXPECT_TRUE(std::equal(big.begin(), big.end(), plain.begin()));
  std::vector<double, PrefaultedAllocator<double>> small(100, 1.5);  // from operator new
  small.push_back(2.5);
  EXPECT_EQ(small.size(), 101u);
  EXPECT_EQ(small.back(), 2.5);
  big.clear();
  big.shrink_to_fit();  // given back: a second block maps afresh
  big.resize(std::size_t{1} << 20, 3);
  EXPECT_EQ(big[1000], 3);
}

}  // namespace
}  // namespace d2m
