#pragma once
// The pose stream's publication point: one producer (the engine's pose clock) and any number of
// consumers (viewer, network outputs, recorder), none of which can hold the producer up.
//
// A ring of fixed slots, each guarded by a sequence lock: the writer makes the slot's version odd, writes,
// then makes it even; a reader copies the slot and keeps the copy only if the version was even and
// unchanged around the copy. A reader that falls more than the ring's length behind loses the oldest
// poses (and can tell, from the sequence numbers); it never blocks the writer. All memory is allocated at
// construction.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

namespace d2m {

struct PoseFrame {
  std::uint64_t seq = 0;  // 1, 2, 3 ... (0: no pose yet)
  double t = 0;           // audio time the pose belongs to, seconds
  double bpm = 0;
  bool beat = false;      // a beat falls within this frame's 10 ms
  bool locked = false;    // the planner is beat-locked
  char segment = ' ';     // the music's live section label, if any
  // Per joint: local translation (x, y, z) and rotation (w, x, y, z).
  std::vector<float> joints;
};

class PoseBus {
 public:
  PoseBus(size_t joint_count, size_t capacity = 256)
      : joints_(joint_count), slots_(capacity), data_(capacity * joint_count * 7, 0.0f) {
    for (auto& s : slots_) s.version.store(0, std::memory_order_relaxed);
  }
  size_t joint_count() const { return joints_; }

  // Producer. `joint_data` holds joint_count * 7 floats.
  void publish(double t, double bpm, bool beat, bool locked, char segment, const float* joint_data) {
    const std::uint64_t seq = head_.load(std::memory_order_relaxed) + 1;
    Slot& s = slots_[seq % slots_.size()];
    const std::uint64_t v = s.version.load(std::memory_order_relaxed);
    s.version.store(v + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    s.seq.store(seq, std::memory_order_relaxed);
    s.t.store(t, std::memory_order_relaxed);
    s.bpm.store(bpm, std::memory_order_relaxed);
    s.flags.store((beat ? 1u : 0u) | (locked ? 2u : 0u) | (static_cast<unsigned>(static_cast<unsigned char>(segment)) << 8),
                  std::memory_order_relaxed);
    float* dst = data_.data() + (seq % slots_.size()) * joints_ * 7;
    for (size_t i = 0; i < joints_ * 7; ++i) std::atomic_ref<float>(dst[i]).store(joint_data[i], std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    s.version.store(v + 2, std::memory_order_release);
    head_.store(seq, std::memory_order_release);
  }

  // Sequence number of the newest pose (0 if none yet).
  std::uint64_t newest() const { return head_.load(std::memory_order_acquire); }

  // Copies pose number `seq` into out; false if it is not published yet or was already overwritten.
  bool read(std::uint64_t seq, PoseFrame& out) const {
    if (seq == 0 || seq > newest()) return false;
    const Slot& s = slots_[seq % slots_.size()];
    out.joints.resize(joints_ * 7);
    for (int attempt = 0; attempt < 8; ++attempt) {
      const std::uint64_t v0 = s.version.load(std::memory_order_acquire);
      if (v0 & 1u) continue;
      if (s.seq.load(std::memory_order_relaxed) != seq) return false;
      out.seq = seq;
      out.t = s.t.load(std::memory_order_relaxed);
      out.bpm = s.bpm.load(std::memory_order_relaxed);
      const unsigned f = s.flags.load(std::memory_order_relaxed);
      out.beat = f & 1u, out.locked = f & 2u, out.segment = static_cast<char>(f >> 8);
      float* src = data_.data() + (seq % slots_.size()) * joints_ * 7;
      for (size_t i = 0; i < joints_ * 7; ++i)
        out.joints[i] = std::atomic_ref<float>(src[i]).load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (s.version.load(std::memory_order_relaxed) == v0) return true;
    }
    return false;
  }
  bool read_newest(PoseFrame& out) const { return read(newest(), out); }

 private:
  struct Slot {
    std::atomic<std::uint64_t> version{0}, seq{0};
    std::atomic<double> t{0}, bpm{0};
    std::atomic<unsigned> flags{0};
  };
  size_t joints_;
  std::vector<Slot> slots_;
  mutable std::vector<float> data_;
  std::atomic<std::uint64_t> head_{0};
};

}  // namespace d2m
