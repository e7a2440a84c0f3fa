#pragma once
// Stage outputs over OSC/UDP (liblo), each on its own thread so that a slow network never holds up the
// engine:
//  - Osc, for VJ tools (Resolume, TouchDesigner, QLab ...): one value per address where it can be, under
//    a prefix (/d2m by default). At 100 Hz: PREFIX/phase (f 0..1 within the beat), PREFIX/bar/phase
//    (f 0..1 within the bar). At each beat: PREFIX/beat (i index, i beat in bar, f bpm, f confidence),
//    and PREFIX/downbeat (i 1) on the first beat of a bar. PREFIX/lock (i 0|1) when the dancer locks to
//    the beat or loses it (and every second), PREFIX/tempo (f bpm), PREFIX/intensity (f 0..1, against
//    the range of the last 30 s) and PREFIX/intensity/db (f), PREFIX/segment (i index) and
//    PREFIX/segment/label (s), PREFIX/source (s: audio, link, midi-clock or tap) when the beat followed
//    changes. With a lead, everything is sent that much before its time on the
//    engine's clock: beats and phases come from a beat grid the tracker's beats anchor, so a lead of
//    any length works.
//  - Vmc: the VMC protocol (v2.7) at the pose stream's rate (100 Hz), for avatars: the pose retargeted
//    onto the canonical humanoid (rt/motion/humanoid_retarget), so each /VMC/Ext/Bone/Pos carries the
//    normalised local rotation a VRM avatar takes as it is, whatever the source rig. Per pose:
//    /VMC/Ext/OK (i loaded, i calibration state, i calibration mode, i tracking), /VMC/Ext/T (f time),
//    /VMC/Ext/Root/Pos (s "root", the floor position) and a Bone/Pos per present humanoid bone, the
//    Hips carrying its height; positions scaled to an avatar whose hips are vmc_hip_height above the
//    floor; Unity's left-handed axes (x mirrored); split into bundles of at most 1,200 bytes.
#include <atomic>
#include <memory>
#include <boost/lockfree/spsc_queue.hpp>
#include <string>
#include <thread>
#include <vector>

#include "rt/live/event_queue.hpp"
#include "rt/live/pose_bus.hpp"
#include "rt/motion/humanoid_retarget.hpp"
#include "rt/motion/skeleton.hpp"

typedef void* lo_address;

namespace d2m {

struct OscOptions {
  std::string prefix = "/d2m";
  double lead_s = 0;              // send this much early
  double output_latency_s = 0;    // the engine's: poses on the bus are this far ahead of its clock
  double vmc_hip_height = 0.93;   // metres: a typical adult avatar's
};

inline constexpr int kVmcDefaultPort = 39539;  // the VMC protocol's receiver port
inline constexpr int kVmcBundleBytes = 1200;

class OscOutput {
 public:
  enum class Protocol { Osc, Vmc };
  // `target` is HOST:PORT. Throws InputError for an unusable target or prefix.
  OscOutput(const std::string& target, Protocol protocol, const PoseBus& bus, const Skeleton& skeleton, const OscOptions& options = {});
  ~OscOutput();
  OscOutput(const OscOutput&) = delete;
  OscOutput& operator=(const OscOutput&) = delete;

  void start();
  void stop();
  // From one producer thread (the engine's): queued, sent by this output's thread; dropped when full.
  void notify(const MusicEvent& e);
  std::uint64_t messages_sent() const { return sent_.load(); }
  std::uint64_t send_errors() const { return errors_.load(); }
  std::uint64_t events_dropped() const { return dropped_.load(); }  // notify() found the queue full

 private:
  void run();
  void run_osc();
  void send_event(const MusicEvent& e);
  void send_beat(const MusicEvent& e);
  void send_f(const char* address, float v);
  void send_i(const char* address, int v);
  void send_pose(const PoseFrame& f);

  Protocol protocol_;
  OscOptions opt_;
  std::string a_phase_, a_bar_phase_, a_beat_, a_downbeat_, a_lock_, a_tempo_, a_intensity_, a_intensity_db_, a_segment_, a_segment_label_;
  std::string a_input_db_, a_input_quiet_, a_source_;
  const PoseBus& bus_;
  Skeleton skeleton_;
  lo_address addr_ = nullptr;
  // The Vmc thread's own state, allocated here.
  std::unique_ptr<HumanoidRetarget> retarget_;
  Pose pose_;
  std::vector<Eigen::Vector3d> fk_pos_;
  std::vector<Eigen::Quaterniond> fk_rot_;
  HumanoidPose humanoid_;
  boost::lockfree::spsc_queue<MusicEvent, boost::lockfree::capacity<1024>> events_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> sent_{0}, errors_{0}, dropped_{0};
  // The Osc thread's own state.
  int beat_index_ = 0, segment_index_ = 0;
  std::vector<std::pair<double, float>> intensity_window_;  // (time, dB) of the last 30 s
};

}  // namespace d2m
