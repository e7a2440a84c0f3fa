#pragma once
// The tap beat source: a VJ taps the beat (a key in the viewer, /d2m/tap over OSC from a phone or a pad).
// Taps less than two seconds apart make one run; from the third on, a least-squares line through the
// run's last eight taps gives the tempo and the phase (the run's first tap is a downbeat, until the user
// says otherwise with "this is the downbeat"). Taps come from any thread; a lock serialises them (never
// the audio callback's, which does not see taps).
#include <array>
#include <cstdint>
#include <mutex>

#include "beat_source.hpp"

namespace d2m {

class TapSource : public BeatSource {
 public:
  explicit TapSource(int beats_per_bar = 4) : meter_(beats_per_bar < 1 ? 4 : beats_per_bar) {}
  BeatSourceKind kind() const override { return BeatSourceKind::Tap; }
  // A tap at `us` on the engine's clock (rt/core/raw_clock.hpp).
  void tap(std::int64_t us);
  // Forgets the taps (the user chose another source).
  void clear();
  static constexpr int kMinTaps = 3;

 private:
  std::mutex m_;
  int meter_;
  static constexpr int kRun = 8;
  std::array<std::int64_t, kRun> us_{};
  std::int64_t count_ = 0;  // taps in the run
  BeatGrid grid_;
};

}  // namespace d2m
