#pragma once
// Stage outputs over OSC/UDP (liblo), each on its own thread so that a slow network never holds up the
// engine:
//  - Osc: /d2m/beat (f time, f bpm, f confidence), /d2m/tempo (f bpm), /d2m/intensity (f dB),
//    /d2m/segment (s label), for VJ software (Resolume, TouchDesigner ...).
//  - Vmc: the VMC protocol at the pose stream's rate (100 Hz): a bundle per pose with /VMC/Ext/OK (i 1),
//    /VMC/Ext/T (f time), /VMC/Ext/Root/Pos (s "root", 7 f) and /VMC/Ext/Bone/Pos (s bone, 7 f) for every
//    joint with a Unity humanoid name. Positions in metres (a skeleton taller than 5 units is taken to be
//    in cm), converted to Unity's left-handed axes (x mirrored); each bone's rotation is relative to its
//    nearest mapped ancestor, so helper joints between them are folded in.
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <string>
#include <thread>
#include <vector>

#include "rt/live/event_queue.hpp"
#include "rt/live/pose_bus.hpp"
#include "rt/motion/skeleton.hpp"

typedef void* lo_address;

namespace d2m {

class OscOutput {
 public:
  enum class Protocol { Osc, Vmc };
  // `target` is HOST:PORT. Throws InputError for an unusable target.
  OscOutput(const std::string& target, Protocol protocol, const PoseBus& bus, const Skeleton& skeleton);
  ~OscOutput();
  OscOutput(const OscOutput&) = delete;
  OscOutput& operator=(const OscOutput&) = delete;

  void start();
  void stop();
  // From one producer thread (the engine's): queued, sent by this output's thread; dropped when full.
  void notify(const MusicEvent& e);
  std::uint64_t messages_sent() const { return sent_.load(); }
  std::uint64_t send_errors() const { return errors_.load(); }

 private:
  void run();
  void send_event(const MusicEvent& e);
  void send_pose(const PoseFrame& f);

  Protocol protocol_;
  const PoseBus& bus_;
  Skeleton skeleton_;
  lo_address addr_ = nullptr;
  std::vector<std::string> bone_names_;
  std::vector<int> mapped_parent_;  // nearest ancestor with a name, -1 for none
  double unit_ = 1.0;
  boost::lockfree::spsc_queue<MusicEvent, boost::lockfree::capacity<1024>> events_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> sent_{0}, errors_{0};
};

}  // namespace d2m
