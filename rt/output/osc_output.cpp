#include "osc_output.hpp"

#include <lo/lo.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "rt/core/error.hpp"
#include "rt/live/beat_source.hpp"
#include "rt/motion/pose.hpp"

namespace d2m {

OscOutput::OscOutput(const std::string& target, Protocol protocol, const PoseBus& bus, const Skeleton& s, const OscOptions& options)
    : protocol_(protocol), opt_(options), bus_(bus), skeleton_(s) {
  const std::string& pre = opt_.prefix;
  if (pre.size() < 2 || pre[0] != '/' || pre.back() == '/' || pre.find_first_of(" #*,?[]{}") != std::string::npos)
    throw InputError("OSC prefix \"" + pre + "\" must start with / and hold no spaces or OSC pattern characters (like /d2m)");
  a_phase_ = pre + "/phase", a_bar_phase_ = pre + "/bar/phase", a_beat_ = pre + "/beat", a_downbeat_ = pre + "/downbeat";
  a_lock_ = pre + "/lock", a_tempo_ = pre + "/tempo", a_intensity_ = pre + "/intensity", a_intensity_db_ = pre + "/intensity/db";
  a_segment_ = pre + "/segment", a_segment_label_ = pre + "/segment/label";
  a_input_db_ = pre + "/input/db", a_input_quiet_ = pre + "/input/quiet", a_source_ = pre + "/source";
  const auto colon = target.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= target.size())
    throw InputError("OSC target \"" + target + "\" is not HOST:PORT");
  const std::string host = target.substr(0, colon), port = target.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos) throw InputError("OSC target \"" + target + "\": the port is not a number (want HOST:PORT)");
  addr_ = lo_address_new(host.c_str(), port.c_str());
  if (!addr_) throw InputError("OSC target \"" + target + "\" cannot be resolved");
  if (protocol_ == Protocol::Vmc) {
    if (!std::isfinite(opt_.vmc_hip_height) || opt_.vmc_hip_height < 0.2 || opt_.vmc_hip_height > 5.0)
      throw InputError("VMC hip height must be between 0.2 and 5 metres");
    retarget_ = std::make_unique<HumanoidRetarget>(s, opt_.vmc_hip_height);
    pose_.resize(s.joints.size());
  }
}

OscOutput::~OscOutput() {
  stop();
  if (addr_) lo_address_free(static_cast<lo_address>(addr_));
}

void OscOutput::start() {
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void OscOutput::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void OscOutput::notify(const MusicEvent& e) {
  if (protocol_ == Protocol::Osc && !events_.push(e)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void OscOutput::send_f(const char* address, float v) {
  (lo_send(static_cast<lo_address>(addr_), address, "f", v) < 0 ? errors_ : sent_)++;
}

void OscOutput::send_i(const char* address, int v) {
  (lo_send(static_cast<lo_address>(addr_), address, "i", v) < 0 ? errors_ : sent_)++;
}

void OscOutput::send_beat(const MusicEvent& e) {
  const int r = lo_send(static_cast<lo_address>(addr_), a_beat_.c_str(), "iiff", ++beat_index_, static_cast<int>(e.beat_in_bar),
                        static_cast<float>(e.bpm), e.confidence);
  (r < 0 ? errors_ : sent_)++;
  if (e.beat_in_bar == 1) send_i(a_downbeat_.c_str(), 1);
}

// Events other than beats go out as they come; beats wait for their time (run_osc).
void OscOutput::send_event(const MusicEvent& e) {
  switch (e.kind) {
    case MusicEvent::Kind::Tempo: send_f(a_tempo_.c_str(), static_cast<float>(e.bpm)); break;
    case MusicEvent::Kind::Intensity: {
      // Normalised against the range of the last 30 s (at least 6 dB wide), so that 0..1 spans the
      // song's own quiet and loud whatever the input gain.
      intensity_window_.emplace_back(e.time_s, e.value);
      size_t drop = 0;
      while (drop < intensity_window_.size() && intensity_window_[drop].first < e.time_s - 30.0) ++drop;
      intensity_window_.erase(intensity_window_.begin(), intensity_window_.begin() + static_cast<std::ptrdiff_t>(drop));
      float lo = e.value, hi = e.value;
      for (const auto& [t, db] : intensity_window_) lo = std::min(lo, db), hi = std::max(hi, db);
      lo = std::min(lo, hi - 6.0f);
      send_f(a_intensity_.c_str(), std::clamp((e.value - lo) / (hi - lo), 0.0f, 1.0f));
      send_f(a_intensity_db_.c_str(), e.value);
      send_f(a_input_db_.c_str(), e.input_dbfs);
      send_i(a_input_quiet_.c_str(), e.input_quiet ? 1 : 0);
      break;
    }
    case MusicEvent::Kind::Segment: {
      send_i(a_segment_.c_str(), ++segment_index_);
      const char label[2] = {e.label, 0};
      (lo_send(static_cast<lo_address>(addr_), a_segment_label_.c_str(), "s", label) < 0 ? errors_ : sent_)++;
      break;
    }
    case MusicEvent::Kind::Source: {
      const char* name = beat_source_name(static_cast<BeatSourceKind>(static_cast<int>(e.value)));
      (lo_send(static_cast<lo_address>(addr_), a_source_.c_str(), "s", name) < 0 ? errors_ : sent_)++;
      break;
    }
    case MusicEvent::Kind::Beat:
    case MusicEvent::Kind::Downbeat: break;  // scheduled by run_osc
  }
}

// One pose goes out as bundles of at most kVmcBundleBytes (one UDP datagram each, under the Ethernet
// MTU, as the reference senders keep them): the first opens with OK, T and the root, then the bones.
void OscOutput::send_pose(const PoseFrame& f) {
  const size_t nj = skeleton_.joints.size();
  for (size_t j = 0; j < nj; ++j) {
    const float* p = f.joints.data() + j * 7;
    pose_.translation[j] = {p[0], p[1], p[2]};
    pose_.rotation[j] = Eigen::Quaterniond(p[3], p[4], p[5], p[6]);
  }
  forward_kinematics(skeleton_, pose_, fk_pos_, fk_rot_);
  retarget_->retarget(fk_pos_, fk_rot_, humanoid_);
  // Right-handed (a dancer facing +z has its left at +x) to Unity's left-handed axes: mirror x; a
  // rotation (w, x, y, z) becomes (w, x, -y, -z).
  auto put7 = [](lo_message m, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    for (double v : {-p.x(), p.y(), p.z(), q.x(), -q.y(), -q.z(), q.w()}) lo_message_add_float(m, static_cast<float>(v));
  };
  lo_bundle b = lo_bundle_new(LO_TT_IMMEDIATE);
  auto send = [&] {
    const int r = lo_send_bundle(static_cast<lo_address>(addr_), b);
    lo_bundle_free_recursive(b);
    (r < 0 ? errors_ : sent_)++;
  };
  auto add = [&](const char* path, lo_message m) {
    if (lo_bundle_length(b) + 4 + lo_message_length(m, path) > kVmcBundleBytes) send(), b = lo_bundle_new(LO_TT_IMMEDIATE);
    lo_bundle_add_message(b, path, m);
  };
  lo_message ok = lo_message_new();
  for (int v : {1, 3, 0, 1}) lo_message_add_int32(ok, v);  // loaded, calibrated, normal calibration mode, tracking
  add("/VMC/Ext/OK", ok);
  lo_message tm = lo_message_new();
  lo_message_add_float(tm, static_cast<float>(f.t));
  add("/VMC/Ext/T", tm);
  lo_message root = lo_message_new();
  lo_message_add_string(root, "root");
  put7(root, Eigen::Vector3d(humanoid_.hips.x(), 0.0, humanoid_.hips.z()), Eigen::Quaterniond::Identity());
  add("/VMC/Ext/Root/Pos", root);
  for (int bone = 0; bone < kHumanBones; ++bone) {
    if (!retarget_->has(bone)) continue;
    // The hips' position is its height over the root (which carries the floor position); the other
    // bones keep the avatar's own lengths, so their positions are not read and are sent as zero.
    const bool hips = bone == index_of(HumanBone::Hips);
    lo_message m = lo_message_new();
    lo_message_add_string(m, human_bone_name(static_cast<HumanBone>(bone)));
    put7(m, hips ? Eigen::Vector3d(0.0, humanoid_.hips.y(), 0.0) : Eigen::Vector3d::Zero(), humanoid_.local[static_cast<size_t>(bone)]);
    add("/VMC/Ext/Bone/Pos", m);
  }
  send();
}

void OscOutput::run() {
  if (protocol_ == Protocol::Osc) return run_osc();
  std::uint64_t last = bus_.newest();
  PoseFrame f;
  while (running_.load(std::memory_order_relaxed)) {
    const std::uint64_t n = bus_.newest();
    if (n > last + 8) last = n - 1;  // fell behind (freewheel): skip to the present, do not flood the network
    while (last < n) {
      ++last;
      if (bus_.read(last, f)) send_pose(f);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

// The engine's clock is read off the pose bus (each pose carries its time, published output_latency_s
// ahead of it) and carried between poses by the wall clock. The tracker's beats anchor a beat grid (the
// last beat, its tempo and its place in the bar); beats are sent where the grid puts them, at the
// clock plus the lead, so that the beat message and the phase's wrap come together and a lead works
// for any length (a beat the tracker then places differently moves the grid, and is not sent twice).
void OscOutput::run_osc() {
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
  std::uint64_t last_pose = 0;
  double pose_t = 0;
  Clock::time_point pose_wall{};
  double anchor_t = 0, period = 0.5, sent_t = -1e9;
  float confidence = 0;
  int anchor_bar = 1, meter = 4;
  bool have_beat = false;
  int locked = -1;
  auto next_phase = Clock::now(), next_lock = Clock::now();
  PoseFrame f;
  MusicEvent e;
  while (running_.load(std::memory_order_relaxed)) {
    while (events_.pop(e)) {
      if (e.kind != MusicEvent::Kind::Beat) {
        send_event(e);
        continue;
      }
      // A beat within half a period of one already sent is that beat: the grid moves, nothing is resent.
      if (e.bpm > 0) period = 60.0 / e.bpm;
      anchor_t = e.time_s;
      confidence = e.confidence;
      anchor_bar = std::max(1, static_cast<int>(e.beat_in_bar));
      meter = std::max(1, static_cast<int>(e.meter));
      if (std::abs(anchor_t - sent_t) < 0.5 * period) sent_t = anchor_t;
      have_beat = true;
    }
    const std::uint64_t n = bus_.newest();
    if (n != last_pose && bus_.read(n, f)) {
      last_pose = n;
      pose_t = f.t - opt_.output_latency_s;
      pose_wall = Clock::now();
      if (static_cast<int>(f.locked) != locked || Clock::now() >= next_lock) {
        locked = f.locked;
        send_i(a_lock_.c_str(), locked);
        next_lock = Clock::now() + std::chrono::seconds(1);
      }
    }
    if (last_pose > 0) {
      const double now = pose_t + std::min(since(pose_wall), 0.1) + opt_.lead_s;  // the clock plus the lead
      // Four beats past the tracker's last one, the grid stops: the music has (the tracker resets on a pause).
      const bool running_grid = have_beat && now < anchor_t + 4.0 * period;
      if (running_grid) {
        const double k = std::floor((now - anchor_t) / period + 1e-9);
        const double due = anchor_t + std::max(0.0, k) * period;
        if (now >= anchor_t && due > sent_t + 0.5 * period) {
          MusicEvent b;
          b.bpm = 60.0 / period;
          b.beat_in_bar = static_cast<std::int8_t>((anchor_bar - 1 + static_cast<int>(std::max(0.0, k))) % meter + 1);
          b.confidence = confidence;
          send_beat(b);
          sent_t = due;
          next_phase = Clock::now();  // the phase's wrap goes out with the beat, not up to a tick later
        }
      }
      if (Clock::now() >= next_phase) {
        float phase = 0, bar_phase = 0;
        if (running_grid && now >= anchor_t) {
          const double beats = (now - anchor_t) / period;
          const double whole = std::floor(beats + 1e-9);  // the same rounding as the beat's own
          phase = static_cast<float>(std::max(0.0, beats - whole));
          const int in_bar = (anchor_bar - 1 + static_cast<int>(whole)) % meter;
          bar_phase = static_cast<float>((in_bar + phase) / meter);
        }
        send_f(a_phase_.c_str(), phase);
        send_f(a_bar_phase_.c_str(), bar_phase);
        next_phase += std::chrono::milliseconds(10);
        if (next_phase < Clock::now()) next_phase = Clock::now() + std::chrono::milliseconds(10);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  while (events_.pop(e))
    if (e.kind != MusicEvent::Kind::Beat) send_event(e);
}

}  // namespace d2m
