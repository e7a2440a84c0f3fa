// OSC and VMC against a real receiver on loopback (a liblo server in this test): message names,
// argument types and rates, with d2m live playing a click track in real time.
#include <gtest/gtest.h>
#include <lo/lo.h>

#include <map>
#include <mutex>
#include <set>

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
};

int on_message(const char* path, const char* types, lo_arg** argv, int, lo_message, void* user) {
  auto* r = static_cast<Received*>(user);
  std::lock_guard<std::mutex> lock(r->m);
  r->types[path].insert(types);
  ++r->count[path];
  if (std::string(path) == "/VMC/Ext/Bone/Pos") r->bones.insert(&argv[0]->s);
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
  EXPECT_EQ(rx.types["/d2m/beat"], std::set<std::string>{"fff"});
  EXPECT_EQ(rx.types["/d2m/tempo"], std::set<std::string>{"f"});
  EXPECT_EQ(rx.types["/d2m/intensity"], std::set<std::string>{"f"});
  EXPECT_EQ(rx.types["/VMC/Ext/Root/Pos"], std::set<std::string>{"sfffffff"});
  EXPECT_EQ(rx.types["/VMC/Ext/Bone/Pos"], std::set<std::string>{"sfffffff"});
  EXPECT_EQ(rx.types["/VMC/Ext/OK"], std::set<std::string>{"i"});
  EXPECT_GE(rx.count["/d2m/beat"], 6) << "120 bpm for 6 s, after lock-in";
  EXPECT_NEAR(rx.count["/d2m/intensity"], 60, 8) << "10 per second";
  // The VMC stream at 100 Hz: about 600 poses in 6 s of real time.
  EXPECT_NEAR(rx.count["/VMC/Ext/Root/Pos"], 600, 40);
  for (const char* bone : {"Hips", "Spine", "Chest", "Head", "LeftUpperArm", "RightLowerArm", "LeftUpperLeg", "RightFoot"})
    EXPECT_TRUE(rx.bones.count(bone)) << bone;
  std::filesystem::remove_all(dir);
}

TEST(Osc, ABadTargetIsAClearError) {
  const auto r = test::run_d2m("live --motions builtin --file /dev/null --headless --osc nowhere");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const auto dir = test::temp_dir("osc-bad");
  write_wav_mono((dir / "c.wav").string(), test::click_track(120, 2, 0.5, 48000), 48000);
  const auto r2 = test::run_d2m("live --motions builtin --file " + (dir / "c.wav").string() + " --headless --osc localhost:notaport");
  EXPECT_EQ(r2.exit_code, 2) << r2.output;
  EXPECT_NE(r2.output.find("HOST:PORT"), std::string::npos) << r2.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace d2m
