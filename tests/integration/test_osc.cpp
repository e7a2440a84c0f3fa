// OSC and VMC against a real receiver on loopback (a liblo server in this test): message names,
// argument types and rates, with d2m live playing a click track in real time.
#include <gtest/gtest.h>
#include <lo/lo.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <mutex>
#include <set>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "process.hpp"
#include "rt/motion/humanoid.hpp"
#include "rt/motion/pose.hpp"
#include "rt/audio/audio_file.hpp"
#include "synth_audio.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

struct Received {
  std::mutex m;
  std::map<std::string, std::set<std::string>> types;  // path -> argument type strings seen
  std::map<std::string, int> count;
  std::set<std::string> bones;
  std::vector<double> root_wall;  // arrival times of /VMC/Ext/Root/Pos
  std::vector<float> input_db;    // /d2m/input/db values
  std::vector<int> input_quiet;   // /d2m/input/quiet values
};

int on_message(const char* path, const char* types, lo_arg** argv, int, lo_message, void* user) {
  auto* r = static_cast<Received*>(user);
  std::lock_guard<std::mutex> lock(r->m);
  r->types[path].insert(types);
  ++r->count[path];
  if (std::string(path) == "/VMC/Ext/Bone/Pos") r->bones.insert(&argv[0]->s);
  if (std::string(path) == "/d2m/input/db" && types[0] == 'f') r->input_db.push_back(argv[0]->f);
  if (std::string(path) == "/d2m/input/quiet" && types[0] == 'i') r->input_quiet.push_back(argv[0]->i);
  if (std::string(path) == "/VMC/Ext/Root/Pos")
    r->root_wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
  return 0;
}

TEST(Osc, BeatsTempoAndVmcBonesArriveWithTheRightTypesAndRates) {
  const auto dir = test::temp_dir("osc");
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(120, 8, 0.5, 48000), 48000);
  Received rx;
  lo_server_thread osc = lo_server_thread_new(nullptr, nullptr);  // a free port each
  lo_server_thread vmc = lo_server_thread_new(nullptr, nullptr);
  ASSERT_TRUE(osc && vmc);
  lo_server_thread_add_method(osc, nullptr, nullptr, on_message, &rx);
  lo_server_thread_add_method(vmc, nullptr, nullptr, on_message, &rx);
  lo_server_thread_start(osc);
  lo_server_thread_start(vmc);
  const int osc_port = lo_server_thread_get_port(osc), vmc_port = lo_server_thread_get_port(vmc);
  const auto r = test::run_d2m("live --motions builtin --file " + (dir / "clicks.wav").string() + " --headless --duration 6 --osc 127.0.0.1:" +
                               std::to_string(osc_port) + " --vmc 127.0.0.1:" + std::to_string(vmc_port));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  lo_server_thread_stop(osc);
  lo_server_thread_stop(vmc);
  lo_server_thread_free(osc);
  lo_server_thread_free(vmc);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::lock_guard<std::mutex> lock(rx.m);
  EXPECT_EQ(rx.types["/d2m/beat"], std::set<std::string>{"iiff"});
  EXPECT_EQ(rx.types["/d2m/phase"], std::set<std::string>{"f"});
  EXPECT_EQ(rx.types["/d2m/bar/phase"], std::set<std::string>{"f"});
  EXPECT_EQ(rx.types["/d2m/lock"], std::set<std::string>{"i"});
  EXPECT_EQ(rx.types["/d2m/intensity/db"], std::set<std::string>{"f"});
  EXPECT_EQ(rx.types["/d2m/tempo"], std::set<std::string>{"f"});
  EXPECT_EQ(rx.types["/d2m/intensity"], std::set<std::string>{"f"});
  EXPECT_EQ(rx.types["/VMC/Ext/Root/Pos"], std::set<std::string>{"sfffffff"});
  EXPECT_EQ(rx.types["/VMC/Ext/Bone/Pos"], std::set<std::string>{"sfffffff"});
  EXPECT_EQ(rx.types["/VMC/Ext/OK"], std::set<std::string>{"iiii"});  // v2.7: loaded, calibration state and mode, tracking
  EXPECT_GE(rx.count["/d2m/beat"], 6) << "120 bpm for 6 s, after lock-in";
  EXPECT_NEAR(rx.count["/d2m/intensity"], 60, 8) << "10 per second";
  // The input level beside it: quiet until the first click (at 0.5 s), then clicks at full scale, well
  // above the silence gate, never quiet again.
  EXPECT_EQ(rx.types["/d2m/input/db"], std::set<std::string>{"f"});
  EXPECT_EQ(rx.types["/d2m/input/quiet"], std::set<std::string>{"i"});
  EXPECT_EQ(rx.count["/d2m/input/db"], rx.count["/d2m/intensity"]);
  ASSERT_GT(rx.input_db.size(), 20u);
  EXPECT_GT(*std::min_element(rx.input_db.begin() + 20, rx.input_db.end()), -40.0f) << "after the first 2 s";
  EXPECT_LE(*std::max_element(rx.input_db.begin(), rx.input_db.end()), 0.5f);
  const auto heard = std::find(rx.input_quiet.begin(), rx.input_quiet.end(), 0);
  ASSERT_NE(heard, rx.input_quiet.end());
  EXPECT_LE(heard - rx.input_quiet.begin(), 7) << "the first click is heard within 0.7 s";
  EXPECT_GE(heard - rx.input_quiet.begin(), 3) << "and the silence before it was quiet";
  EXPECT_TRUE(std::all_of(heard, rx.input_quiet.end(), [](int q) { return q == 0; }));
  // The VMC stream at 100 Hz: about 600 poses in 6 s of real time.
  EXPECT_NEAR(rx.count["/VMC/Ext/Root/Pos"], 600, 40);
  for (const char* bone : {"Hips", "Spine", "Chest", "Head", "LeftUpperArm", "RightLowerArm", "LeftUpperLeg", "RightFoot"})
    EXPECT_TRUE(rx.bones.count(bone)) << bone;
  std::filesystem::remove_all(dir);
}

// OSC's wire format, enough to read d2m's VMC bundles: big-endian 32-bit words, strings padded to 4.
struct OscReader {
  const unsigned char* p;
  size_t n, at = 0;
  bool ok = true;
  std::int32_t i32() {
    if (at + 4 > n) return ok = false, 0;
    const std::uint32_t v = (std::uint32_t{p[at]} << 24) | (std::uint32_t{p[at + 1]} << 16) | (std::uint32_t{p[at + 2]} << 8) | p[at + 3];
    at += 4;
    return static_cast<std::int32_t>(v);
  }
  float f32() {
    const std::int32_t v = i32();
    float f;
    std::memcpy(&f, &v, 4);
    return f;
  }
  std::string str() {
    size_t e = at;
    while (e < n && p[e]) ++e;
    if (e >= n) return ok = false, std::string();
    std::string out(reinterpret_cast<const char*>(p + at), e - at);
    at = (e + 4) & ~size_t{3};
    return out;
  }
};

struct VmcMessage {
  std::string address;
  std::string bone;
  std::vector<float> f;
};

// A bundle's messages; false when it is not a well-formed bundle of messages.
bool parse_bundle(const std::vector<unsigned char>& d, std::vector<VmcMessage>& out) {
  OscReader r{d.data(), d.size()};
  if (r.str() != "#bundle") return false;
  r.i32(), r.i32();  // time tag
  while (r.ok && r.at < d.size()) {
    const auto size = static_cast<size_t>(r.i32());
    if (!r.ok || r.at + size > d.size()) return false;
    OscReader m{d.data() + r.at, size};
    r.at += size;
    VmcMessage msg;
    msg.address = m.str();
    const std::string types = m.str();
    for (size_t k = 1; k < types.size(); ++k) {
      if (types[k] == 's') msg.bone = m.str();
      else if (types[k] == 'f') msg.f.push_back(m.f32());
      else m.i32();
    }
    if (!m.ok) return false;
    out.push_back(std::move(msg));
  }
  return r.ok;
}

// A VMC avatar's view: datagrams on the protocol's default port, each at most 1,200 bytes, and the
// rotations, put back into d2m's right-handed axes and applied to a reference T-pose humanoid, stand a
// dancer up: head over hips over feet, the hips at the asked height.
TEST(Osc, VmcGoesToPort39539InBundlesOfAtMost1200BytesAndStandsAnAvatarUp) {
  const auto dir = test::temp_dir("vmc");
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(120, 4, 0.5, 48000), 48000);
  const int sock = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(39539);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << "port 39539 is taken";
  timeval tv{0, 200000};
  ::setsockopt(sock, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::vector<std::vector<unsigned char>> datagrams;
  std::atomic<bool> done{false};
  std::thread rx([&] {
    std::vector<unsigned char> buf(65536);
    while (!done) {
      const ssize_t n = ::recv(sock, buf.data(), buf.size(), 0);
      if (n > 0) datagrams.emplace_back(buf.begin(), buf.begin() + n);
    }
  });
  // The shipped salsa capture (no --motions), an avatar with 1.0 m hips.
  const auto r = test::run_d2m("live --file " + (dir / "clicks.wav").string() + " --headless --duration 3 --vmc 127.0.0.1 --vmc-hip-height 1.0");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  done = true;
  rx.join();
  ::close(sock);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_GT(datagrams.size(), 200u);
  const Skeleton avatar = reference_humanoid(1.0);
  std::map<std::string, Eigen::Quaterniond> bones;
  Eigen::Vector3d root = Eigen::Vector3d::Zero(), hips = Eigen::Vector3d::Zero();
  size_t largest = 0;
  int poses = 0, standing = 0;
  double hip_sum = 0;
  auto stand = [&] {  // the pose gathered since the last OK
    if (bones.size() < 15) return;
    Pose p;
    p.resize(avatar.joints.size());
    for (size_t j = 0; j < avatar.joints.size(); ++j) {
      p.translation[j] = avatar.joints[j].offset;
      if (auto it = bones.find(avatar.joints[j].name); it != bones.end()) p.rotation[j] = it->second;
    }
    p.translation[0] = root + hips;
    std::vector<Eigen::Vector3d> pos;
    std::vector<Eigen::Quaterniond> rot;
    forward_kinematics(avatar, p, pos, rot);
    const double head = pos[static_cast<size_t>(index_of(HumanBone::Head))].y(), hip = pos[0].y();
    const double foot = std::min(pos[static_cast<size_t>(index_of(HumanBone::LeftFoot))].y(), pos[static_cast<size_t>(index_of(HumanBone::RightFoot))].y());
    ++poses;
    standing += head > hip + 0.3 && hip > foot + 0.5;
    hip_sum += hip;
  };
  for (const auto& d : datagrams) {
    largest = std::max(largest, d.size());
    std::vector<VmcMessage> msgs;
    ASSERT_TRUE(parse_bundle(d, msgs)) << "a datagram that is not an OSC bundle";
    for (const auto& m : msgs) {
      if (m.address == "/VMC/Ext/OK") stand(), bones.clear();
      if (m.f.size() != 7) continue;
      // Unity (left-handed) back to right-handed: x mirrored, a rotation's y and z negated.
      const Eigen::Vector3d pos(-m.f[0], m.f[1], m.f[2]);
      const Eigen::Quaterniond q(m.f[6], m.f[3], -m.f[4], -m.f[5]);
      if (m.address == "/VMC/Ext/Root/Pos") root = pos;
      if (m.address == "/VMC/Ext/Bone/Pos") {
        bones[m.bone] = q.normalized();
        if (m.bone == "Hips") hips = pos;
      }
    }
  }
  stand();
  std::printf("VMC: %zu datagrams, the largest %zu bytes; %d poses, %d standing, mean hip height %.3f m\n", datagrams.size(), largest, poses,
              standing, poses ? hip_sum / poses : 0.0);
  EXPECT_LE(largest, 1200u);
  EXPECT_GT(poses, 200);
  EXPECT_GE(standing, poses * 95 / 100) << "a salsa dancer stands";
  EXPECT_NEAR(hip_sum / std::max(1, poses), 0.95, 0.1) << "hips about the avatar's height (1.0 m), a little lower in dance";
  std::filesystem::remove_all(dir);
}

TEST(Osc, ABadTargetIsAClearError) {
  // A good song each time, so that only the OSC option can be what is refused.
  const auto dir = test::temp_dir("osc-bad");
  write_wav_mono((dir / "c.wav").string(), test::click_track(120, 2, 0.5, 48000), 48000);
  const auto r = test::run_d2m("live --motions builtin --file " + (dir / "c.wav").string() + " --headless --osc nowhere");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("HOST:PORT"), std::string::npos) << r.output;
  const auto r3 = test::run_d2m("live --motions builtin --file " + (dir / "c.wav").string() + " --headless --osc 127.0.0.1:9 --osc-prefix 'no slash'");
  EXPECT_EQ(r3.exit_code, 2) << r3.output;
  EXPECT_NE(r3.output.find("prefix"), std::string::npos) << r3.output;
  const auto r2 = test::run_d2m("live --motions builtin --file " + (dir / "c.wav").string() + " --headless --osc localhost:notaport");
  EXPECT_EQ(r2.exit_code, 2) << r2.output;
  EXPECT_NE(r2.output.find("HOST:PORT"), std::string::npos) << r2.output;
  std::filesystem::remove_all(dir);
}

// The VJ stream through a real receiver: oscdump (liblo-tools), each line stamped on arrival with the
// monotonic clock (the same clock as steady_clock here). The engine's clock is read from the VMC stream
// (/VMC/Ext/T, sent as each pose is published) to a second oscdump.
struct Line {
  double at;
  std::string address;
  std::vector<std::string> args;
};

int free_udp_port() {
  lo_server s = lo_server_new(nullptr, nullptr);
  const int port = lo_server_get_port(s);
  lo_server_free(s);
  return port;
}

std::vector<Line> read_stamped(const std::filesystem::path& p) {
  std::vector<Line> out;
  std::ifstream in(p);
  std::string text;
  while (std::getline(in, text)) {
    std::istringstream ls(text);
    Line l;
    if (!(ls >> l.at)) continue;
    std::string tok;
    while (ls >> tok && tok[0] != '/') {
    }  // a bundle's time tag, if any, comes first
    if (tok.empty() || tok[0] != '/') continue;
    l.address = tok;
    std::string types;
    ls >> types;
    while (ls >> tok) l.args.push_back(tok);
    out.push_back(std::move(l));
  }
  return out;
}

struct VjRun {
  std::vector<Line> osc;
  double wall_minus_engine = 0;  // median over VMC poses
  std::vector<double> beats;     // the tracker's beats (engine time), from the events log
  std::string log;
};

VjRun run_vj(const std::filesystem::path& dir, const std::string& wav, int lead_ms) {
  VjRun r;
  const int osc_port = free_udp_port(), vmc_port = free_udp_port();
  const std::string stamp = " | /usr/bin/python3 -u -c \"import sys, time\nfor l in sys.stdin: print('%.6f' % time.monotonic(), l, end='', flush=True)\"";
  const auto osc_file = dir / ("osc-" + std::to_string(lead_ms) + ".txt"), vmc_file = dir / ("vmc-" + std::to_string(lead_ms) + ".txt");
  test::Process osc_dump("oscdump -L " + std::to_string(osc_port) + stamp, osc_file.string());
  test::Process vmc_dump("oscdump -L " + std::to_string(vmc_port) + stamp, vmc_file.string());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto events = dir / ("ev-" + std::to_string(lead_ms) + ".jsonl");
  const auto res = test::run_d2m("live --motions builtin --file " + wav + " --headless --osc 127.0.0.1:" + std::to_string(osc_port) +
                                 " --vmc 127.0.0.1:" + std::to_string(vmc_port) + " --osc-lead-ms " + std::to_string(lead_ms) +
                                 " --events " + events.string());
  r.log = res.output;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  osc_dump.signal(SIGTERM), vmc_dump.signal(SIGTERM);
  osc_dump.wait(5), vmc_dump.wait(5);
  if (res.exit_code != 0) return r;
  r.osc = read_stamped(osc_file);
  std::vector<double> d;
  for (const auto& l : read_stamped(vmc_file))
    if (l.address == "/VMC/Ext/T" && !l.args.empty()) d.push_back(l.at - std::stod(l.args[0]));
  if (!d.empty()) {
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    r.wall_minus_engine = d[d.size() / 2];
  }
  std::istringstream ev(test::read_text(events));
  std::string line;
  while (std::getline(ev, line))
    if (line.find("\"type\":\"beat\"") != std::string::npos) {
      const auto at = line.find("\"t\":");
      if (at != std::string::npos) r.beats.push_back(std::stod(line.substr(at + 4)));
    }
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(Osc, VjPhaseRisesWrapsOnTheBeatAndTheLeadShiftsIt) {
  const auto dir = test::temp_dir("osc-vj");
  const std::string wav = (dir / "clicks.wav").string();
  write_wav_mono(wav, test::click_track(120, 9, 0.5, 48000), 48000);
  std::map<int, double> lead_of;
  for (int lead_ms : {0, 100}) {
    const VjRun r = run_vj(dir, wav, lead_ms);
    ASSERT_FALSE(r.osc.empty()) << r.log;
    ASSERT_GT(r.beats.size(), 8u) << r.log;
    const double t0 = r.osc.front().at + 3.0;  // after lock-in
    std::vector<double> beat_at, leads;
    std::vector<std::pair<double, double>> phase;
    int downbeats = 0;
    for (const auto& l : r.osc) {
      if (l.at < t0 || l.at > r.osc.back().at - 0.5) continue;
      if (l.address == "/d2m/beat") {
        beat_at.push_back(l.at);
        double best = 1e9;  // the tracker's beat nearest to where the engine's clock was when this one came
        const double engine = l.at - r.wall_minus_engine;
        for (double b : r.beats)
          if (std::abs(b - engine - lead_ms / 1000.0) < std::abs(best)) best = b - engine - lead_ms / 1000.0;
        leads.push_back(best + lead_ms / 1000.0);
      }
      if (l.address == "/d2m/phase") phase.emplace_back(l.at, std::stod(l.args.at(0)));
      if (l.address == "/d2m/downbeat") ++downbeats;
    }
    ASSERT_GE(beat_at.size(), 8u) << "120 bpm for 5 s";
    EXPECT_GE(downbeats, 1);
    // 100 Hz, rising between beats, wrapping within a tick of each beat message.
    EXPECT_NEAR(static_cast<double>(phase.size()) / (phase.back().first - phase.front().first), 100.0, 8.0);
    int wraps = 0, unexplained = 0, falls = 0;
    double worst = 0;
    for (size_t i = 1; i < phase.size(); ++i) {
      const double dv = phase[i].second - phase[i - 1].second;
      if (dv < -0.5) {
        ++wraps;
        EXPECT_LT(phase[i].second, 0.1);
        EXPECT_GT(phase[i - 1].second, 0.9);
        double nearest = 1e9;
        for (double b : beat_at) nearest = std::min(nearest, std::abs(b - phase[i].first));
        // A wrap goes out with the first 10 ms tick at or after the beat; half a tick more for the two
        // messages' delivery, which oscdump stamps on arrival and a busy machine delays.
        unexplained += nearest > 0.015;
        worst = std::max(worst, nearest);
      } else if (dv < -0.02) {
        ++falls;
      }
    }
    EXPECT_GE(wraps, static_cast<int>(beat_at.size()) - 2);
    EXPECT_EQ(unexplained, 0) << "phase wraps more than one 10 ms tick (and delivery) from a beat message";
    std::cout << "[ osc ] lead " << lead_ms << " ms: the furthest phase wrap from a beat message " << worst * 1000 << " ms\n";
    EXPECT_LE(falls, 2) << "the phase falls back between beats";
    lead_of[lead_ms] = median(leads);
  }
  // Beats on time without a lead (the engine clock and the beat events agree), and the lead moves every
  // message that much earlier.
  std::cout << "[ osc ] beat messages vs the tracker's beats on the engine clock: lead 0 -> " << lead_of[0] * 1000
            << " ms early, lead 100 -> " << lead_of[100] * 1000 << " ms early\n";
  EXPECT_NEAR(lead_of[0], 0.0, 0.006);
  EXPECT_NEAR(lead_of[100] - lead_of[0], 0.100, 0.002);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace d2m
