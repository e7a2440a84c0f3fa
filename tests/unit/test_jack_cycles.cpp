// The input's and the player's bookkeeping of cycles JACK ran without them (rt/audio/jack_client).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rt/audio/jack_client.hpp"

namespace d2m {
namespace {

TEST(JackCycles, CountsTheFramesBetweenOneCycleAndTheNext) {
  JackCycles c(48000);
  EXPECT_EQ(c.missed(1000, 256), 0u);  // the first cycle has nothing before it
  EXPECT_EQ(c.missed(1256, 256), 0u);
  EXPECT_EQ(c.missed(1512 + 7 * 256, 256), 7u * 256);  // seven cycles without us
  EXPECT_EQ(c.missed(1512 + 8 * 256, 512), 0u);        // a new buffer size from here
  EXPECT_EQ(c.missed(1512 + 8 * 256 + 512, 512), 0u);
  // JACK's frame counter wraps at 2^32; a cycle that starts before the expected one is not a miss.
  JackCycles w(48000);
  w.missed(0xFFFFFF00u, 256);
  EXPECT_EQ(w.missed(0x100u, 256), 256u);
  EXPECT_EQ(w.missed(0x100u, 256), 0u);
}

TEST(JackCycles, MissedFramesAreHandedOnAsGapsUpToAQuarterSecond) {
  JackCycles c(48000);
  std::vector<int> pieces;
  std::vector<std::int64_t> times;
  int with_channels = 0;
  const AudioCallback cb = [&](const float* const* ch, int n, int frames, std::int64_t us) {
    with_channels += ch != nullptr || n != 0;
    pieces.push_back(frames);
    times.push_back(us);
  };
  EXPECT_EQ(c.hand_gap(cb, 1792, 42), 1792u);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0], 1792);
  pieces.clear();
  EXPECT_EQ(c.hand_gap(cb, 5 * 48000, 42), 12000u);  // a stopped process: a quarter second of it, no more
  int total = 0;
  for (int p : pieces) {
    total += p;
    EXPECT_LE(p, 4096);
  }
  EXPECT_EQ(total, 12000);
  for (auto t : times) EXPECT_EQ(t, 42);
  EXPECT_EQ(with_channels, 0) << "a gap carries no samples";
  EXPECT_EQ(c.hand_gap(AudioCallback{}, 100, 0), 100u);  // no one to hear it: nothing called
}

}  // namespace
}  // namespace d2m
