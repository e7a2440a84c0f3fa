#include "osc_output.hpp"

#include <lo/lo.h>

#include <chrono>

#include "rt/core/error.hpp"
#include "rt/motion/humanoid_map.hpp"
#include "rt/motion/pose.hpp"

namespace d2m {

OscOutput::OscOutput(const std::string& target, Protocol protocol, const PoseBus& bus, const Skeleton& s)
    : protocol_(protocol), bus_(bus), skeleton_(s) {
  const auto colon = target.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= target.size())
    throw InputError("OSC target \"" + target + "\" is not HOST:PORT");
  const std::string host = target.substr(0, colon), port = target.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos) throw InputError("OSC target \"" + target + "\": the port is not a number (want HOST:PORT)");
  addr_ = lo_address_new(host.c_str(), port.c_str());
  if (!addr_) throw InputError("OSC target \"" + target + "\" cannot be resolved");
  bone_names_ = unity_humanoid_names(s);
  mapped_parent_.assign(s.joints.size(), -1);
  for (size_t j = 0; j < s.joints.size(); ++j) {
    int p = s.joints[j].parent;
    while (p >= 0 && bone_names_[static_cast<size_t>(p)].empty()) p = s.joints[static_cast<size_t>(p)].parent;
    mapped_parent_[j] = p;
  }
  unit_ = s.rest_height() > 5.0 ? 0.01 : 1.0;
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
  if (protocol_ == Protocol::Osc) events_.push(e);
}

void OscOutput::send_event(const MusicEvent& e) {
  const auto a = static_cast<lo_address>(addr_);
  int r = 0;
  switch (e.kind) {
    case MusicEvent::Kind::Beat:
      r = lo_send(a, "/d2m/beat", "fff", static_cast<float>(e.time_s), static_cast<float>(e.bpm), e.confidence);
      break;
    case MusicEvent::Kind::Tempo: r = lo_send(a, "/d2m/tempo", "f", static_cast<float>(e.bpm)); break;
    case MusicEvent::Kind::Intensity: r = lo_send(a, "/d2m/intensity", "f", e.value); break;
    case MusicEvent::Kind::Segment: {
      const char label[2] = {e.label, 0};
      r = lo_send(a, "/d2m/segment", "s", label);
      break;
    }
    case MusicEvent::Kind::Downbeat: r = lo_send(a, "/d2m/downbeat", "f", static_cast<float>(e.time_s)); break;
  }
  (r < 0 ? errors_ : sent_)++;
}

void OscOutput::send_pose(const PoseFrame& f) {
  const size_t nj = skeleton_.joints.size();
  Pose pose;
  pose.resize(nj);
  for (size_t j = 0; j < nj; ++j) {
    const float* p = f.joints.data() + j * 7;
    pose.translation[j] = {p[0], p[1], p[2]};
    pose.rotation[j] = Eigen::Quaterniond(p[3], p[4], p[5], p[6]);
  }
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  forward_kinematics(skeleton_, pose, pos, rot);
  lo_bundle b = lo_bundle_new(LO_TT_IMMEDIATE);
  auto add = [&](const char* path, lo_message m) { lo_bundle_add_message(b, path, m); };
  lo_message ok = lo_message_new();
  lo_message_add_int32(ok, 1);
  add("/VMC/Ext/OK", ok);
  lo_message tm = lo_message_new();
  lo_message_add_float(tm, static_cast<float>(f.t));
  add("/VMC/Ext/T", tm);
  // Right-handed BVH to left-handed Unity: mirror x; a rotation (w, x, y, z) becomes (w, x, -y, -z).
  auto put7 = [&](lo_message m, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    lo_message_add_float(m, static_cast<float>(-p.x() * unit_));
    lo_message_add_float(m, static_cast<float>(p.y() * unit_));
    lo_message_add_float(m, static_cast<float>(p.z() * unit_));
    lo_message_add_float(m, static_cast<float>(q.x()));
    lo_message_add_float(m, static_cast<float>(-q.y()));
    lo_message_add_float(m, static_cast<float>(-q.z()));
    lo_message_add_float(m, static_cast<float>(q.w()));
  };
  lo_message root = lo_message_new();
  lo_message_add_string(root, "root");
  put7(root, Eigen::Vector3d(pos[0].x(), 0.0, pos[0].z()), Eigen::Quaterniond::Identity());
  add("/VMC/Ext/Root/Pos", root);
  for (size_t j = 0; j < nj; ++j) {
    if (bone_names_[j].empty()) continue;
    const int a = mapped_parent_[j];
    Eigen::Vector3d lp;
    Eigen::Quaterniond lq;
    if (a < 0) {
      lp = Eigen::Vector3d(0.0, pos[j].y(), 0.0);  // the hips: height above the root on the floor
      lq = rot[j];
    } else {
      const auto au = static_cast<size_t>(a);
      lq = rot[au].conjugate() * rot[j];
      lp = rot[au].conjugate() * (pos[j] - pos[au]);
    }
    lo_message m = lo_message_new();
    lo_message_add_string(m, bone_names_[j].c_str());
    put7(m, lp, lq.normalized());
    add("/VMC/Ext/Bone/Pos", m);
  }
  const int r = lo_send_bundle(static_cast<lo_address>(addr_), b);
  lo_bundle_free_recursive(b);
  (r < 0 ? errors_ : sent_)++;
}

void OscOutput::run() {
  std::uint64_t last = bus_.newest();
  PoseFrame f;
  MusicEvent e;
  while (running_.load(std::memory_order_relaxed)) {
    while (events_.pop(e)) send_event(e);
    if (protocol_ == Protocol::Vmc) {
      const std::uint64_t n = bus_.newest();
      if (n > last + 8) last = n - 1;  // fell behind (freewheel): skip to the present, do not flood the network
      while (last < n) {
        ++last;
        if (bus_.read(last, f)) send_pose(f);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  while (events_.pop(e)) send_event(e);
}

}  // namespace d2m
