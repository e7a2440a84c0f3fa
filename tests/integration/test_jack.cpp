// The live engine against a real JACK server (jackd with the dummy driver, started and stopped here):
// beat events in JACK frames for a click track played by d2m's own player client, the server dying
// mid-run and coming back, and `d2m view` playing a song through JACK on JACK's clock (under Xvfb).
#include <gtest/gtest.h>
#include <jack/jack.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "jack_server.hpp"
#include "process.hpp"
#include "rt/audio/audio_file.hpp"
#include "rt/audio/jack_client.hpp"
#include "rt/core/raw_clock.hpp"
#include "synth_audio.hpp"
#include "test_support.hpp"
#include "xvfb.hpp"

namespace d2m {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using test::JackServer;
using test::read_events;
using test::wait_for_port;

const std::string d2m_bin = D2M_BINARY;
// d2m's start-up (the procedural library is generated and analysed) takes seconds in a sanitizer build.
constexpr double kStartTimeout = 60;

void quiet(const char*) {}
const bool g_quiet = (jack_set_error_function(quiet), jack_set_info_function(quiet), true);

// A click track played into `d2m live --jack` by d2m's own player: returns how many beat events fall
// in 4-13.5 s of the clicks and how many of those are within 30 ms of a click, both in JACK frames (so a
// lost or doubled frame anywhere in the engine's audio clock shows as beats off the clicks).
// `resize_to` > 0 changes the server's buffer size with jack_bufsize 5 s into the song.
struct OnClicks {
  int beats = 0, on = 0;
  std::string log;
};
OnClicks beats_on_clicks(const fs::path& dir, int server, int period, int resize_to = 0) {
  OnClicks out;
  JackServer jack(dir, server, period);
  if (!jack.start()) return out.log = "jackd did not start: " + jack.log(), out;
  std::vector<double> clicks;
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(120, 14, 0.5, 48000, &clicks), 48000);
  test::Process live(d2m_bin + " live --motions builtin --jack --headless --duration 16 --events " + (dir / "ev.jsonl").string(),
                     (dir / "live.log").string());
  if (!wait_for_port("d2m-live:in", kStartTimeout)) return out.log = test::read_text(dir / "live.log"), out;
  test::Process play(d2m_bin + " play --jack " + (dir / "clicks.wav").string() + " --connect d2m-live:in", (dir / "play.log").string());
  if (resize_to > 0) {
    std::this_thread::sleep_for(std::chrono::seconds(5));
    if (std::system(("jack_bufsize " + std::to_string(resize_to) + " > /dev/null").c_str()) != 0) return out.log = "jack_bufsize failed", out;
  }
  if (play.wait(40) != 0) return out.log = "player: " + test::read_text(dir / "play.log"), out;
  const std::string played = test::read_text(dir / "play.log");
  const auto at = played.find("first_frame");
  if (at == std::string::npos || played.find("rate 48000") == std::string::npos) return out.log = "player: " + played, out;
  long long first = -1;
  std::istringstream(played.substr(at)).ignore(12) >> first;
  if (live.wait(40) != 0) return out.log = "live: " + test::read_text(dir / "live.log"), out;
  out.log = test::read_text(dir / "live.log");
  for (const auto& e : read_events(dir / "ev.jsonl")) {
    if (e["type"] != "beat") continue;
    const double t = (e["frame"].get<long long>() - first) / 48000.0;  // the beat's JACK frame, as a time in the click file
    if (t < 4.0 || t > 13.5) continue;
    ++out.beats;
    double best = 1e9;
    for (double c : clicks) best = std::min(best, std::abs(c - t));
    out.on += best < 0.03;
  }
  return out;
}

TEST(Jack, BeatEventsArriveWithTheRightJackFrames) {
  const auto dir = test::temp_dir("jack-beats");
  const OnClicks r = beats_on_clicks(dir, 0, 256);
  std::cout << "[ live ] " << r.log.substr(r.log.rfind("d2m live:") == std::string::npos ? 0 : r.log.rfind("d2m live:")) << std::flush;
  EXPECT_GE(r.beats, 16) << "about 19 beats in 4-13.5 s at 120 bpm\n" << r.log;
  EXPECT_GE(r.on, r.beats - 1) << r.on << " of " << r.beats << " beat events within 30 ms of a click, in JACK frames";
  fs::remove_all(dir);
}

// Periods longer than the engine's buffers, and a buffer-size change while it listens: every frame is
// still heard (the analyzer takes long periods in chunks), so the beats stay on the clicks.
TEST(Jack, LongPeriodsAndABufferSizeChangeKeepTheBeatsOnTheClicks) {
  struct Case {
    int period, resize_to;
  };
  for (const Case c : {Case{4096, 0}, Case{8192, 0}, Case{256, 8192}}) {
    const auto dir = test::temp_dir("jack-period");
    const OnClicks r = beats_on_clicks(dir, 8, c.period, c.resize_to);  // one server name, one case after another
    const std::string what = "period " + std::to_string(c.period) + (c.resize_to ? ", then " + std::to_string(c.resize_to) : "");
    // 19 clicks in 4-13.5 s; at least 80 % of them get a beat event within 30 ms.
    EXPECT_GE(r.on, 16) << what << ": " << r.on << " of " << r.beats << " beat events on a click\n" << r.log;
    EXPECT_LE(r.beats, 21) << what;
    fs::remove_all(dir);
  }
}

TEST(Jack, LiveFilePlayedIntoJackIsDancedOnJackTime) {
  const auto dir = test::temp_dir("jack-play");
  JackServer server(dir, 2);
  ASSERT_TRUE(server.start()) << server.log();
  std::vector<double> clicks;
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(120, 10, 0.5, 48000, &clicks), 48000);
  const auto r = test::run_d2m("live --motions builtin --file " + (dir / "clicks.wav").string() + " --play-jack --headless --events " + (dir / "ev.jsonl").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int beats = 0, on = 0;
  for (const auto& e : read_events(dir / "ev.jsonl")) {
    if (e["type"] != "beat" || e["t"] < 4.0) continue;
    ++beats;
    double best = 1e9;
    for (double c : clicks) best = std::min(best, std::abs(c - e["t"].get<double>()));
    on += best < 0.03;
  }
  EXPECT_GE(beats, 8);
  EXPECT_GE(on, beats - 1) << "the song's own clock: beats on the clicks";
  fs::remove_all(dir);
}

// Playback of a finished dance with its song: with a JACK server running, PortAudio's default output is
// JACK, and the picture follows the frames JACK has played (an idle or missing clock would leave the
// dance at 0 s, or end it early).
TEST(Jack, ViewPlaysTheSongThroughJackOnItsClock) {
  const auto dir = test::temp_dir("jack-view");
  JackServer server(dir, 3);
  ASSERT_TRUE(server.start()) << server.log();
  test::Xvfb x(dir);
  ASSERT_TRUE(x.ok()) << test::read_text(dir / "xvfb.log");
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(120, 6, 0.5, 48000), 48000);
  std::ostringstream bvh;
  bvh << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
         "  End Site\n  {\n    OFFSET 0 50 0\n  }\n}\nMOTION\nFrames: 300\nFrame Time: 0.02\n";
  for (int f = 0; f < 300; ++f) bvh << f * 0.1 << " 90 0 0 0 " << f * 1.2 << "\n";
  test::write_text(dir / "d.bvh", bvh.str());
  const auto t0 = std::chrono::steady_clock::now();
  test::Process view(d2m_bin + " view " + (dir / "d.bvh").string() + " --audio " + (dir / "clicks.wav").string() + " --duration 2",
                     (dir / "view.log").string());
  const int rc = view.wait(kStartTimeout);  // a clock that never moves would keep the window open
  if (rc < 0) view.signal(SIGKILL), view.wait(5);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string out = test::read_text(dir / "view.log");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("(JACK Audio Connection Kit)"), std::string::npos) << out;
  const auto at = out.find("played ");
  ASSERT_NE(at, std::string::npos) << out;
  const double played = std::stod(out.substr(at + 7));
  EXPECT_GE(played, 2.0);
  EXPECT_LT(played, 2.3) << "the window quits on the first frame past the duration";
  EXPECT_GE(wall, 1.9) << "played in real time, at JACK's pace";
  fs::remove_all(dir);
}

TEST(Jack, ServerStopsMidRunAndComesBack) {
  const auto dir = test::temp_dir("jack-fault");
  JackServer server(dir, 1);
  ASSERT_TRUE(server.start()) << server.log();
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(120, 30, 0.5, 48000), 48000);
  test::Process live(d2m_bin + " live --motions builtin --jack --headless --events " + (dir / "ev.jsonl").string() + " --record " + (dir / "rec.bvh").string(),
                     (dir / "live.log").string());
  ASSERT_TRUE(wait_for_port("d2m-live:in", kStartTimeout)) << test::read_text(dir / "live.log");
  const auto t0 = std::chrono::steady_clock::now();
  test::Process player(d2m_bin + " play --jack " + (dir / "clicks.wav").string() + " --connect d2m-live:in", (dir / "play1.log").string());
  std::this_thread::sleep_for(std::chrono::seconds(7));
  server.stop();  // mid-song
  EXPECT_NE(player.wait(10), 0) << "the player says the server went away";
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_TRUE(live.running()) << "the engine survives the server's death\n" << test::read_text(dir / "live.log");
  ASSERT_TRUE(server.start()) << server.log();
  // The engine reconnects by itself (given time: under ThreadSanitizer on a busy machine it once took
  // more than 10 s).
  ASSERT_TRUE(wait_for_port("d2m-live:in", 30)) << test::read_text(dir / "live.log");
  test::Process player2(d2m_bin + " play --jack " + (dir / "clicks.wav").string() + " --connect d2m-live:in", (dir / "play2.log").string());
  std::this_thread::sleep_for(std::chrono::seconds(7));
  live.signal(SIGINT);
  EXPECT_EQ(live.wait(10), 0) << test::read_text(dir / "live.log");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string log = test::read_text(dir / "live.log");
  EXPECT_NE(log.find("went away"), std::string::npos) << log;
  EXPECT_NE(log.find("reconnected"), std::string::npos) << log;
  const auto events = read_events(dir / "ev.jsonl");
  double hold_t = -1, resume_t = -1;
  int beats_before = 0, beats_after = 0, kf_during = 0;
  for (const auto& e : events)
    if (e["type"] == "holdover" && hold_t < 0) hold_t = e["t"];
    else if (e["type"] == "audio_resumed") resume_t = e["t"];
  ASSERT_GT(hold_t, 0);
  ASSERT_GT(resume_t, hold_t + 1.0);
  for (const auto& e : events) {
    const double t = e["t"];
    if (e["type"] == "beat") (t < hold_t ? beats_before : beats_after) += t > resume_t || t < hold_t;
    if (e["type"] == "keyframe" && t > hold_t && t < resume_t) ++kf_during;
  }
  EXPECT_GT(beats_before, 5);
  EXPECT_GT(beats_after, 5) << "beats again after the reconnection";
  EXPECT_GT(kf_during, 1) << "the dancer kept dancing through the outage";
  // The pose stream never stopped: about 100 poses per wall-clock second, outage included.
  const std::string bvh = test::read_text(dir / "rec.bvh");
  const long frames = std::stol(bvh.substr(bvh.find("Frames: ") + 8));
  EXPECT_GT(frames, static_cast<long>(0.85 * 100 * wall)) << frames << " poses in " << wall << " s";
  fs::remove_all(dir);
}

// The median of (predicted beat - click) over the beats within 70 ms of a click, nearest-rank as the
// latency report's p50.
double median_prediction_ms(const std::vector<double>& predicted, const std::vector<double>& clicks) {
  std::vector<double> err;
  std::vector<bool> taken(clicks.size(), false);
  for (double t : predicted) {
    size_t best = clicks.size();
    double d = 0.07;
    for (size_t k = 0; k < clicks.size(); ++k)
      if (std::abs(clicks[k] - t) <= d) d = std::abs(clicks[k] - t), best = k;
    if (best == clicks.size() || taken[best]) continue;
    taken[best] = true;
    err.push_back((t - clicks[best]) * 1000.0);
  }
  if (err.empty()) return 1e9;
  std::sort(err.begin(), err.end());
  return err[static_cast<size_t>(std::floor(0.5 * static_cast<double>(err.size() - 1) + 0.5))];
}

TEST(Jack, LatencyAgreesWithJackIodelayAndWithTheEngineOnTheSameClicks) {
  const auto dir = test::temp_dir("jack-latency");
  JackServer jack(dir, 4, 256);
  ASSERT_TRUE(jack.start()) << jack.log();
  // JACK's own tool on a software loop: its out port straight to its in port.
  long long iodelay = -1;
  {
    test::Process io("jack_iodelay", (dir / "iodelay.log").string());
    ASSERT_TRUE(wait_for_port("jack_delay:out", 10));
    ASSERT_EQ(std::system("jack_connect jack_delay:out jack_delay:in"), 0);
    const std::regex frames(R"(([0-9.]+) frames\s+[0-9.]+ ms total roundtrip latency)");
    for (int i = 0; i < 100 && iodelay < 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const std::string text = test::read_text(dir / "iodelay.log");
      for (std::sregex_iterator m(text.begin(), text.end(), frames), end; m != end; ++m) iodelay = std::llround(std::stod((*m)[1]));
    }
    io.signal(SIGTERM);
    io.wait(5);
  }
  ASSERT_GT(iodelay, 0) << test::read_text(dir / "iodelay.log");

  const auto t0 = std::chrono::steady_clock::now();
  // 30 s: the click track changes tempo twice (120, 100, 136 bpm), and the live tracker takes about 3 s to
  // lock to each; in thirds of 20 s it matched about half the clicks, too close to the check below.
  const auto r = test::run_d2m("latency --jack --software-loop --duration 30 --report " + (dir / "r.json").string() + " --plot " +
                               (dir / "r.png").string() + " --write-clicks " + (dir / "clicks.wav").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30 + kStartTimeout);
  const json rep = json::parse(test::read_text(dir / "r.json"));
  EXPECT_EQ(rep["period_frames"], 256);
  EXPECT_LE(std::abs(rep["round_trip_ms"]["frames"].get<double>() - static_cast<double>(iodelay)), 256.0)
      << "d2m " << rep["round_trip_ms"].dump() << ", jack_iodelay " << iodelay << " frames";
  for (const char* k : {"round_trip_ms", "detection_ms", "prediction_error_ms", "engine_ms"})
    for (const char* q : {"mean", "p50", "p90", "max"}) EXPECT_TRUE(rep[k].contains(q)) << k << "." << q;
  for (const char* q : {"mean", "p999", "max"}) EXPECT_TRUE(rep["callback_cpu_pct"].contains(q)) << q;
  EXPECT_TRUE(rep.contains("xruns"));
  // Memory is locked as d2m live locks it, where that is safe: root, or an unlimited memlock.
  rlimit memlock{};
  ASSERT_EQ(getrlimit(RLIMIT_MEMLOCK, &memlock), 0);
  EXPECT_EQ(rep["memory_locked"].get<bool>(), geteuid() == 0 || memlock.rlim_cur == RLIM_INFINITY);
  EXPECT_GT(rep["beats"]["matched"].get<int>(), rep["beats"]["clicks"].get<int>() / 2) << rep["beats"].dump();
  EXPECT_GT(fs::file_size(dir / "r.png"), 1000u);
  // The stages' declared latencies add up to what was measured, beat by beat, between an event's emission
  // and the beat it predicts (detection is that plus the tracker's prediction error).
  const json& declared = rep["declared_latency"];
  std::vector<std::string> stages;
  for (const auto& st : declared["stages"])
    if (st["path"] == "beats") stages.push_back(st["stage"].get<std::string>());
  EXPECT_EQ(stages, (std::vector<std::string>{"resampler", "onsets", "tracker", "callback"}));
  EXPECT_NEAR(declared["measured_pipeline_ms"]["mean"].get<double>(), declared["beats_total_ms"].get<double>(), 2.0) << declared.dump(1);
  EXPECT_NEAR(rep["detection_ms"]["mean"].get<double>(),
              declared["measured_pipeline_ms"]["mean"].get<double>() + rep["prediction_error_ms"]["mean"].get<double>(), 1e-6);

  // The same clicks through `d2m live --file`, as they came back (delayed by the round trip: the tracker's
  // hops fall elsewhere on a shifted signal, which moves its predictions by a few ms): the prediction
  // error the latency command reports is what the engine does on those clicks.
  const auto rt = static_cast<size_t>(rep["round_trip_ms"]["frames"].get<double>());
  std::vector<float> heard(rt, 0.0f);
  const std::vector<float> played = read_audio_mono((dir / "clicks.wav").string(), 48000);
  heard.insert(heard.end(), played.begin(), played.end());
  write_wav_mono((dir / "heard.wav").string(), heard, 48000);
  ASSERT_EQ(test::run_d2m("live --file " + (dir / "heard.wav").string() + " --freewheel --headless -q --motions builtin --rate 48000 "
                          "--period 256 --events " + (dir / "ev.jsonl").string()).exit_code, 0);
  std::vector<double> predicted, clicks;
  for (const auto& e : read_events(dir / "ev.jsonl"))
    if (e["type"] == "beat") predicted.push_back(e["t"].get<double>());
  std::istringstream beats(test::read_text(dir / "clicks.beats"));
  for (double t; beats >> t;) {
    clicks.push_back(t + static_cast<double>(rt) / 48000.0);
    beats.ignore(64, '\n');
  }
  ASSERT_GT(clicks.size(), 30u);
  EXPECT_NEAR(rep["prediction_error_ms"]["p50"].get<double>(), median_prediction_ms(predicted, clicks), 5.0) << rep.dump(1);
  fs::remove_all(dir);
}

TEST(Jack, LatencyWithNothingToHearSaysSoAndWritesNothing) {
  const auto dir = test::temp_dir("jack-latency-bad");
  JackServer jack(dir, 5, 256);
  ASSERT_TRUE(jack.start()) << jack.log();
  const std::string report = (dir / "r.json").string();
  // The dummy driver's capture port is silence: as if the loopback cable were not plugged in.
  const auto t0 = std::chrono::steady_clock::now();
  auto r = test::run_d2m("latency --jack --in system:capture_1 --out system:playback_1 --duration 30 --report " + report);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nothing came back on system:capture_1"), std::string::npos) << r.output;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0 + kStartTimeout / 12);
  EXPECT_FALSE(fs::exists(report));
  r = test::run_d2m("latency --jack --in nosuch:port --report " + report);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no port named nosuch:port"), std::string::npos) << r.output;
  r = test::run_d2m("latency --jack --report " + report);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--software-loop"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(report));
  jack.stop();
  r = test::run_d2m("latency --jack --software-loop --report " + report);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot reach a JACK server"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// The same measurement through a PortAudio device: PortAudio's JACK host API stands in for a sound card
// (its device "system"), with a loopback made by connecting the device's output port to its input port,
// as a cable would. The round trip is the software loop's single period, and the beats are found.
TEST(Jack, LatencyThroughAPortAudioDevice) {
  const auto dir = test::temp_dir("jack-latency-pa");
  JackServer jack(dir, 7, 256);
  ASSERT_TRUE(jack.start()) << jack.log();
  const std::string report = (dir / "r.json").string();
  test::Process d2m(d2m_bin + " latency --device system --period 256 --duration 20 --report " + report, (dir / "d2m.log").string());
  ASSERT_TRUE(wait_for_port("PortAudio:out_0", kStartTimeout)) << test::read_text(dir / "d2m.log");
  jack_status_t st{};
  jack_client_t* c = jack_client_open("loop", JackNoStartServer, &st);
  ASSERT_TRUE(c);
  jack_disconnect(c, "system:capture_1", "PortAudio:in_0");  // the dummy's silence, as if unplugged
  ASSERT_EQ(jack_connect(c, "PortAudio:out_0", "PortAudio:in_0"), 0);
  jack_client_close(c);
  ASSERT_EQ(d2m.wait(20 + kStartTimeout), 0) << test::read_text(dir / "d2m.log");
  const json rep = json::parse(test::read_text(report));
  EXPECT_EQ(rep["period_frames"], 256);
  EXPECT_GE(rep["round_trip_ms"]["frames"].get<double>(), 256.0 - 1) << rep["round_trip_ms"].dump();
  EXPECT_LE(rep["round_trip_ms"]["frames"].get<double>(), 3 * 256.0) << rep["round_trip_ms"].dump();
  std::printf("[ latency ] PortAudio on JACK: round trip %.0f frames, %d of %d clicks matched, prediction error p50 %.1f ms\n",
              rep["round_trip_ms"]["frames"].get<double>(), rep["beats"]["matched"].get<int>(), rep["beats"]["clicks"].get<int>(),
              rep["prediction_error_ms"]["p50"].get<double>());
  EXPECT_GT(rep["beats"]["matched"].get<int>(), rep["beats"]["clicks"].get<int>() / 2) << rep["beats"].dump();
  // A device that cannot be found, or a wrong mix of options, is a clear error.
  auto r = test::run_d2m("latency --device nosuchcard --report " + report + "x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("nosuchcard"), std::string::npos) << r.output;
  r = test::run_d2m("latency --device system --software-loop");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(report + "x"));
  fs::remove_all(dir);
}

// JACK's clock is whatever its server keeps (CLOCK_MONOTONIC_RAW in Debian 12's JACK2, CLOCK_MONOTONIC in
// older ones, a cycle counter or HPET with -c), Link's is CLOCK_MONOTONIC_RAW; the monotonic clocks part
// by what NTP has slewed since boot. A cycle's start, carried onto the engine's clock, is a period or so
// before the engine's now, whichever clock the server keeps.
TEST(Jack, CycleTimesComeOnTheEnginesClock) {
  const auto dir = test::temp_dir("jack-clock");
  JackServer jack(dir, 9, 256);
  ASSERT_TRUE(jack.start()) << jack.log();
  jack_status_t st{};
  jack_client_t* c = jack_client_open("clock", JackNoStartServer, &st);
  ASSERT_TRUE(c);
  ASSERT_EQ(jack_activate(c), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  timespec mono{};
  clock_gettime(CLOCK_MONOTONIC, &mono);
  const double gap_ms = (static_cast<double>(mono.tv_sec) * 1e6 + mono.tv_nsec / 1e3 - static_cast<double>(raw_clock_us())) / 1e3;
  std::vector<double> ahead_ms;
  for (int i = 0; i < 50; ++i) {
    const std::int64_t start = jack_time_on_raw_clock(jack_frames_to_time(c, jack_last_frame_time(c)));
    ahead_ms.push_back((raw_clock_us() - start) / 1e3);
    std::this_thread::sleep_for(std::chrono::milliseconds(7));
  }
  jack_client_close(c);
  std::sort(ahead_ms.begin(), ahead_ms.end());
  std::printf("[ clock ] CLOCK_MONOTONIC - CLOCK_MONOTONIC_RAW here: %.1f ms; now - cycle start on the engine's clock: median %.2f ms, max %.2f ms\n",
              gap_ms, ahead_ms[ahead_ms.size() / 2], ahead_ms.back());
  // The judge is the median: a 5.3 ms period, the dummy driver's late wake-ups, this thread's own.
  EXPECT_GE(ahead_ms[ahead_ms.size() / 2], -1.0);
  EXPECT_LE(ahead_ms[ahead_ms.size() / 2], 2 * 256 / 48.0);
  fs::remove_all(dir);
}

// d2m live --link against a second, real Link peer: the session's tempo is d2m's, and the session's
// beats fall on d2m's beat events. Both read through JACK's frame clock: the peer logs the session beside
// JACK's frame time, d2m logs its beats in JACK frames.
// Halfway, d2m is stopped for 40 ms, as a loaded machine deschedules it: JACK runs its cycles without it,
// and its input of those cycles is gone. Its beats must stay on JACK's clock, on the clicks and in the
// session. (Unheard, the missed cycles put every later beat early by the frames missed: that was this
// test's failure on loaded machines, a steady 20 to 40 ms.)
TEST(Jack, LinkPeersFollowTheTempoAndBeatsD2mHears) {
  const auto dir = test::temp_dir("jack-link");
  JackServer jack(dir, 6, 256);
  ASSERT_TRUE(jack.start()) << jack.log();
  std::vector<double> clicks;
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(123, 14, 0.5, 48000, &clicks), 48000);
  test::Process peer(std::string(D2M_LINK_PEER) + " " + (dir / "peer.txt").string() + " 20", (dir / "peer.log").string());
  test::Process live(d2m_bin + " live --motions builtin --jack --link --headless --duration 16 --events " + (dir / "ev.jsonl").string(),
                     (dir / "live.log").string());
  ASSERT_TRUE(wait_for_port("d2m-live:in", kStartTimeout)) << test::read_text(dir / "live.log");
  test::Process play(d2m_bin + " play --jack " + (dir / "clicks.wav").string() + " --connect d2m-live:in", (dir / "play.log").string());
  std::this_thread::sleep_for(std::chrono::seconds(7));
  ::kill(-live.pid(), SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(40));
  ::kill(-live.pid(), SIGCONT);
  ASSERT_EQ(play.wait(40), 0) << test::read_text(dir / "play.log");
  ASSERT_EQ(live.wait(40), 0) << test::read_text(dir / "live.log");
  ASSERT_EQ(peer.wait(30), 0) << test::read_text(dir / "peer.log");
  const std::string live_log = test::read_text(dir / "live.log");
  EXPECT_NE(live_log.find("Link:"), std::string::npos) << live_log;
  std::smatch missed;
  ASSERT_TRUE(std::regex_search(live_log, missed, std::regex(R"(([0-9.]+) ms of input missed)"))) << live_log;
  EXPECT_GT(std::stod(missed[1]), 0.0) << "the pause did not make d2m miss a cycle: " << live_log;
  const std::string played = test::read_text(dir / "play.log");
  ASSERT_NE(played.find("first_frame"), std::string::npos) << played;
  long long first = -1;
  std::istringstream(played.substr(played.find("first_frame"))).ignore(12) >> first;

  struct Sample {
    double frame, us, beat, tempo;
    int peers;
  };
  std::vector<Sample> samples;
  std::istringstream in(test::read_text(dir / "peer.txt"));
  for (Sample x; in >> x.frame >> x.us >> x.beat >> x.tempo >> x.peers;) samples.push_back(x);
  ASSERT_GT(samples.size(), 100u);
  EXPECT_GE(std::max_element(samples.begin(), samples.end(), [](auto& a, auto& b) { return a.peers < b.peers; })->peers, 1)
      << "the peer never saw d2m in the session";
  // JACK frames to Link microseconds near frame F: the median offset over the peer's samples within half
  // a second (an xrun moves JACK's frame clock against the wall clock, so one offset for the run is not enough).
  auto offset_near = [&](double frame) {
    std::vector<double> offs;
    for (const auto& x : samples)
      if (std::abs(x.frame - frame) < 12000) offs.push_back(x.us - x.frame / 48000.0 * 1e6);
    if (offs.empty()) return std::nan("");
    std::nth_element(offs.begin(), offs.begin() + static_cast<long>(offs.size() / 2), offs.end());
    return offs[offs.size() / 2];
  };

  std::vector<double> phase_ms, tempo_diff;
  int after_pause = 0, on_clicks = 0;
  for (const auto& e : read_events(dir / "ev.jsonl")) {
    if (e["type"] != "beat" || e["t"].get<double>() < 5.0) continue;
    // On the clicks, in JACK frames, after the pause too.
    const double in_song = (e["frame"].get<long long>() - first) / 48000.0;
    if (in_song > 8.0 && in_song < 13.5) {
      double best = 1e9;
      for (double c : clicks) best = std::min(best, std::abs(c - in_song));
      ++after_pause;
      on_clicks += best < 0.03;
    }
    // The beat's JACK frame as a time: a cycle delivers what was captured in the period before it, so
    // the sound at frame F was heard one period before JACK's clock reached F.
    const double frame = static_cast<double>(e["frame"].get<long long>() - 256);
    const double us = offset_near(frame) + frame / 48000.0 * 1e6;
    if (!std::isfinite(us)) continue;
    // The peer's session at that instant, read back from its first sample after it (d2m maps each beat
    // before it happens, so by then the session holds it); beats move with the tempo in between.
    const auto it = std::lower_bound(samples.begin(), samples.end(), us, [](const Sample& x, double u) { return x.us < u; });
    if (it == samples.begin() || it == samples.end()) continue;
    const double beat = it->beat - (it->us - us) / 1e6 * it->tempo / 60.0;
    phase_ms.push_back(std::abs(beat - std::round(beat)) * 60.0 / it->tempo * 1000.0);
    // 100 ms after the beat, the session's tempo is the one d2m heard.
    const auto later = std::lower_bound(samples.begin(), samples.end(), us + 1e5, [](const Sample& x, double u) { return x.us < u; });
    if (later != samples.end()) tempo_diff.push_back(std::abs(later->tempo - e["bpm"].get<double>()));
  }
  ASSERT_GT(phase_ms.size(), 10u);
  std::sort(phase_ms.begin(), phase_ms.end());
  std::sort(tempo_diff.begin(), tempo_diff.end());
  // The median, not every beat: around the pause and the dummy driver's own xruns, JACK's frame clock
  // moves against the wall clock a period at a time (5.3 ms here), which this judge, reading the session
  // through JACK's clock, cannot tell from an error of d2m's; the figures printed below say how far.
  EXPECT_LE(phase_ms[phase_ms.size() / 2], 10.0) << "median " << phase_ms[phase_ms.size() / 2] << " ms";
  EXPECT_GE(after_pause, 9);
  EXPECT_GE(on_clicks, after_pause * 8 / 10) << on_clicks << " of " << after_pause << " beats after the pause within 30 ms of a click";
  EXPECT_LE(tempo_diff[tempo_diff.size() * 9 / 10], 0.5) << "p90 tempo difference " << tempo_diff[tempo_diff.size() * 9 / 10];
  std::printf("Link: %zu beats, session beat vs d2m beat median %.2f ms, p90 %.2f ms, max %.2f ms; tempo difference p90 %.3f bpm; "
              "%s ms of input missed in the pause, then %d of %d beats on the clicks\n",
              phase_ms.size(), phase_ms[phase_ms.size() / 2], phase_ms[phase_ms.size() * 9 / 10], phase_ms.back(),
              tempo_diff[tempo_diff.size() * 9 / 10], missed[1].str().c_str(), on_clicks, after_pause);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace d2m
