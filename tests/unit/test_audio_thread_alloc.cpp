// The audio-callback discipline, checked: over a whole song, OnlineBeatTracker::process() allocates
// nothing. Every operator new in this program is counted while the flag is up.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "offline/demo_song.hpp"
#include "rt/online_beat_tracker.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace d2m {
namespace {

TEST(AudioThread, OnlineTrackerProcessAllocatesNothing) {
  DemoSongSpec spec;
  spec.rate = 22050;
  const DemoSong song = generate_demo_song(spec);
  OnlineBeatTracker tracker;
  MusicEvent e;
  int beats = 0;
  g_allocations = 0;
  g_counting = true;
  for (size_t i = 0; i + 256 <= song.samples.size(); i += 256) beats += tracker.process(&song.samples[i], &e);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(beats, 50);  // and it did its work
  // The counter does count: one allocation while the flag is up is seen.
  g_counting = true;
  auto* probe = new int(3);
  g_counting = false;
  delete probe;
  EXPECT_EQ(g_allocations.load(), 1);
}

}  // namespace
}  // namespace d2m
