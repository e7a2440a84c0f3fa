#pragma once
// The values of ranks k[0] and k[1] (0 = smallest, each below `count`) among the `count` non-negative
// floats that visit_all(f) passes to f, as std::nth_element would find them. Up to copy_up_to of them
// are copied and selected. More are not copied (the structure of an hour has 40 million): non-negative
// floats order as their bit patterns, so two counting passes, over the high and then the low 16 bits,
// find them. The copy is for short songs: the counts (1.5 MB) would be most of the memory their
// analysis touches, and fresh pages are not free.
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace d2m {

template <class VisitAll>
std::array<float, 2> select_ranks(const VisitAll& visit_all, size_t count, std::array<size_t, 2> k, size_t copy_up_to = size_t{1} << 16) {
  if (count <= copy_up_to) {
    std::vector<float> all;
    all.reserve(count);
    visit_all([&](float v) { all.push_back(v); });
    std::array<float, 2> out{};
    for (int r = 0; r < 2; ++r) {
      std::nth_element(all.begin(), all.begin() + static_cast<long>(k[r]), all.end());
      out[r] = all[k[r]];
    }
    return out;
  }
  std::vector<size_t> high_counts(65536), low_counts[2] = {std::vector<size_t>(65536), std::vector<size_t>(65536)};
  const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v); };
  const auto bucket_of_rank = [](const std::vector<size_t>& counts, size_t& rank) {
    size_t b = 0;
    while (rank >= counts[b]) rank -= counts[b++];
    return static_cast<std::uint32_t>(b);
  };
  visit_all([&](float v) { ++high_counts[bits(v) >> 16]; });
  std::array<std::uint32_t, 2> high{};
  for (int r = 0; r < 2; ++r) high[r] = bucket_of_rank(high_counts, k[r]);
  visit_all([&](float v) {
    const std::uint32_t b = bits(v);
    for (int r = 0; r < 2; ++r)
      if ((b >> 16) == high[r]) ++low_counts[r][b & 0xffffu];
  });
  std::array<float, 2> out{};
  for (int r = 0; r < 2; ++r) out[r] = std::bit_cast<float>(high[r] << 16 | bucket_of_rank(low_counts[r], k[r]));
  return out;
}

}  // namespace d2m
