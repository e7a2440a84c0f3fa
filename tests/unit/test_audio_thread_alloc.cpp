// The audio-callback discipline, checked: over a whole song, at the default tempo range and at the
// widest a user may give, OnlineBarTracker::process() and the live engine's callback (mixing,
// libsamplerate, tracker, intensity, event queue) allocate nothing. Every operator new in this program
// is counted while the flag is up, and so is every malloc, calloc and realloc (C libraries such as
// libsamplerate allocate with those) unless a sanitizer owns malloc.
#include <gtest/gtest.h>

// The counting operator new below pairs with free() on purpose.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "offline/music/bar_beat_tracker.hpp"
#include "offline/music/demo_song.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/live/live_engine.hpp"
#include "rt/beat/online_bar_tracker.hpp"

namespace {
// Per thread: only the thread that plays the audio callback counts (the engine thread may allocate).
thread_local bool g_counting = false;
std::atomic<long> g_allocations{0};
}  // namespace

// A sanitizer that owns malloc must keep it (GCC says so with __SANITIZE_ADDRESS__, clang with
// __has_feature, which some headers also define as a stub returning 0).
#if defined(__SANITIZE_ADDRESS__)
#define D2M_SANITIZED_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define D2M_SANITIZED_MALLOC 1
#endif
#endif
#ifndef D2M_SANITIZED_MALLOC
#define D2M_COUNT_MALLOC 1
#endif

#ifdef D2M_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  if (g_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  if (g_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  if (g_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif

void* operator new(std::size_t n) {
  if (g_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  const bool was = g_counting;
  g_counting = false;  // count the new, not the malloc beneath it
  void* p = std::malloc(n ? n : 1);
  g_counting = was;
  if (p) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace d2m {
namespace {

struct TempoRange {
  double min_bpm, max_bpm;
};
class OnlineTracker : public ::testing::TestWithParam<TempoRange> {};

// At the default tempo range and at the widest a user may ask for, whose state space is about twice
// as large: every state is allocated at construction either way.
TEST_P(OnlineTracker, ProcessAllocatesNothing) {
  DemoSongSpec spec;
  spec.rate = 44100;
  const DemoSong song = generate_demo_song(spec);
  OnlineBarConfig cfg;
  cfg.space.min_bpm = GetParam().min_bpm;
  cfg.space.max_bpm = GetParam().max_bpm;
  OnlineBarTracker tracker(cfg);
  MusicEvent e;
  int beats = 0;
  g_allocations = 0;
  g_counting = true;
  for (size_t i = 0; i + 512 <= song.samples.size(); i += 512) beats += tracker.process(&song.samples[i], &e);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(beats, 50);  // and it did its work
  // The counter does count: one allocation while the flag is up is seen.
  g_counting = true;
  void* probe = ::operator new(sizeof(int));  // a call, not a new-expression: it cannot be elided
  g_counting = false;
  ::operator delete(probe);
  EXPECT_EQ(g_allocations.load(), 1);
}

INSTANTIATE_TEST_SUITE_P(Ranges, OnlineTracker,
                         ::testing::Values(TempoRange{BarPointerConfig{}.min_bpm, BarPointerConfig{}.max_bpm},
                                           TempoRange{kSlowestUserBpm, kFastestUserBpm}));

// The whole callback of the live engine at 48 kHz for a song's length: the allocations made while it ran.
long engine_callback_allocations(int period, const TempoRange& range, std::uint64_t* beats) {
  DemoSongSpec spec;
  spec.rate = 48000;
  const DemoSong song = generate_demo_song(spec);
  const MotionDatabase db = builtin_motion_db();
  LiveEngineConfig cfg;
  cfg.input_rate = 48000;
  cfg.freewheel = true;
  cfg.verbose = false;
  cfg.min_bpm = range.min_bpm;
  cfg.max_bpm = range.max_bpm;
  LiveEngine engine(db, cfg);
  engine.start();
  long during = 0;
  for (size_t i = 0; i + static_cast<size_t>(period) <= song.samples.size(); i += static_cast<size_t>(period)) {
    const float* ch = &song.samples[i];
    g_allocations = 0;
    g_counting = true;
    engine.audio(&ch, 1, period);
    g_counting = false;
    during += g_allocations.load();
    engine.wait_caught_up();  // the engine thread allocates as it likes, but not while we count
  }
  engine.stop();
  *beats = engine.stats().beats;
  return during;
}

class EngineCallback : public ::testing::TestWithParam<int> {};

// At 64, 128 and 256 frames, the default tempo range.
TEST_P(EngineCallback, AllocatesNothing) {
  std::uint64_t beats = 0;
  EXPECT_EQ(engine_callback_allocations(GetParam(), {BarPointerConfig{}.min_bpm, BarPointerConfig{}.max_bpm}, &beats), 0);
  EXPECT_GT(beats, 20u);
}

TEST(EngineCallbackWidestRange, AllocatesNothing) {
  std::uint64_t beats = 0;
  EXPECT_EQ(engine_callback_allocations(64, {kSlowestUserBpm, kFastestUserBpm}, &beats), 0);
  EXPECT_GT(beats, 20u);
}

INSTANTIATE_TEST_SUITE_P(Periods, EngineCallback, ::testing::Values(64, 128, 256));

#ifdef D2M_COUNT_MALLOC
TEST(AudioThread, MallocIsCountedToo) {
  g_allocations = 0;
  g_counting = true;
  void* p = std::malloc(100);
  g_counting = false;
  std::free(p);
  EXPECT_EQ(g_allocations.load(), 1);
}
#endif

}  // namespace
}  // namespace d2m
