// The live engine end to end, in process and in freewheel: click tracks in, beat events and beat-locked
// keyframes out; idling through silence and locking in again; the pose stream's clock; the pose bus.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "builtin_db.hpp"
#include "rt/live/live_analyzer.hpp"
#include "rt/live/live_engine.hpp"
#include "rt/live/pose_bus.hpp"
#include "synth_audio.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

using nlohmann::json;

using test::builtin_db;

struct EngineRun {
  std::vector<json> events;
  long recorded_frames = 0;
  LiveStats stats;
};

// Feeds `signal` (mono, 48 kHz) to an engine in freewheel, 256 frames a period.
EngineRun run_engine(const std::vector<float>& signal, const std::string& tag, double output_latency_s = 0.0) {
  const auto dir = test::temp_dir(tag);
  LiveEngineConfig cfg;
  cfg.input_rate = 48000;
  cfg.freewheel = true;
  cfg.verbose = false;
  cfg.output_latency_s = output_latency_s;
  cfg.events_path = (dir / "events.jsonl").string();
  cfg.record_path = (dir / "rec.bvh").string();
  LiveEngine engine(builtin_db(), cfg);
  engine.start();
  for (size_t i = 0; i + 256 <= signal.size(); i += 256) {
    const float* ch = &signal[i];
    engine.audio(&ch, 1, 256);
    engine.wait_caught_up();
  }
  engine.stop();
  EngineRun r;
  r.stats = engine.stats();
  std::istringstream in(test::read_text(dir / "events.jsonl"));
  std::string line;
  while (std::getline(in, line)) r.events.push_back(json::parse(line));
  const std::string bvh = test::read_text(dir / "rec.bvh");
  const auto at = bvh.find("Frames: ");
  if (at != std::string::npos) r.recorded_frames = std::stol(bvh.substr(at + 8));
  std::filesystem::remove_all(dir);
  return r;
}

double nearest(const std::vector<double>& v, double t) {
  double best = 1e9;
  for (double x : v) best = std::min(best, std::abs(x - t));
  return best;
}

TEST(LiveEngine, KeyframesLandOnTheClicks) {
  std::vector<double> clicks;
  const auto s = test::click_track(120, 24, 0.4, 48000, &clicks);
  const EngineRun r = run_engine(s, "live-clicks");
  std::vector<double> locked, beats;
  for (const auto& e : r.events) {
    if (e["type"] == "keyframe" && e["beat_locked"] == true && e["t"] > 5.0) locked.push_back(e["t"]);
    if (e["type"] == "beat") {
      EXPECT_GE(e["t"].get<double>(), e["emitted_t"].get<double>() - 0.03) << "a beat reported well after it happened";
      if (e["t"] > 5.0) beats.push_back(e["t"]);
    }
  }
  ASSERT_GT(locked.size(), 10u);
  std::vector<double> err;
  for (double k : locked) err.push_back(nearest(clicks, k));
  std::sort(err.begin(), err.end());
  EXPECT_LE(err[err.size() / 2], 0.015) << "median keyframe error";
  EXPECT_LE(err[err.size() * 9 / 10], 0.040) << "90th percentile";
  int covered = 0, total = 0;
  for (double c : clicks) {
    if (c < 5.0 || c > 23.0) continue;
    ++total;
    covered += nearest(locked, c) <= 0.05;
  }
  EXPECT_GE(covered, 0.7 * total) << covered << " of " << total << " clicks have a beat-locked keyframe";
  // Every beat event after lock-in is on a click.
  int on = 0;
  for (double b : beats) on += nearest(clicks, b) < 0.04;
  EXPECT_GE(on, static_cast<int>(beats.size()) - 1);
  // The pose stream: 100 poses per second of audio, recorded as they were published.
  EXPECT_NEAR(static_cast<double>(r.recorded_frames), 2400.0, 3.0);
  EXPECT_EQ(static_cast<long>(r.stats.poses), r.recorded_frames);
  EXPECT_GE(r.stats.min_planned_ahead_s, 1.0) << "the planner always holds a second of motion";
  EXPECT_EQ(r.stats.dropped_events, 0u);
}

TEST(LiveEngine, IdlesThroughSilenceAndLocksInAgain) {
  std::vector<double> clicks;
  auto s = test::click_track(110, 40, 0.3, 48000, &clicks);
  // Silence from 12 s to 26 s.
  std::fill(s.begin() + 12 * 48000, s.begin() + 26 * 48000, 0.0f);
  std::erase_if(clicks, [](double c) { return c >= 11.95 && c < 26.0; });
  const EngineRun r = run_engine(s, "live-silence");
  int locked_in_silence = 0, kf_in_silence = 0;
  std::vector<double> locked_after;
  for (const auto& e : r.events) {
    if (e["type"] != "keyframe") continue;
    const double t = e["t"];
    if (t > 18.0 && t < 26.0) ++kf_in_silence, locked_in_silence += e["beat_locked"] == true;
    if (t > 26.0 && e["beat_locked"] == true) locked_after.push_back(t);
  }
  EXPECT_GT(kf_in_silence, 2) << "the dancer keeps moving (idles) in silence";
  EXPECT_EQ(locked_in_silence, 0) << "and does not pretend to follow a beat there";
  ASSERT_FALSE(locked_after.empty());
  EXPECT_LT(locked_after.front(), 26.0 + 5.0) << "locks in again within 5 s of the music's return";
  int on = 0;
  for (double k : locked_after) on += nearest(clicks, k) < 0.04;
  EXPECT_GE(on, 0.8 * static_cast<double>(locked_after.size()));
  EXPECT_NEAR(static_cast<double>(r.recorded_frames), 4000.0, 3.0);
}

// What the silence gate hears, as a user is shown it: the input level (the loudest hop of the last
// 1.5 s) and whether it is below the gate, for music, then the same music 80 dB down, then nothing.
TEST(LiveEngine, ReportsTheInputLevelAndTheSilenceGate) {
  auto s = test::click_track(120, 6, 0.3, 48000);
  float peak = 0;
  for (float v : s) peak = std::max(peak, std::abs(v));
  ASSERT_GT(peak, 0.1f);
  LiveEngineConfig cfg;
  cfg.input_rate = 48000;
  cfg.freewheel = true;
  cfg.verbose = false;
  LiveEngine engine(builtin_db(), cfg);
  engine.start();
  const auto feed = [&](const std::vector<float>& x, float gain) {
    std::vector<float> period(256);
    for (size_t i = 0; i + 256 <= x.size(); i += 256) {
      for (size_t k = 0; k < 256; ++k) period[k] = gain * x[i + k];
      const float* ch = period.data();
      engine.audio(&ch, 1, 256);
      engine.wait_caught_up();
    }
  };
  EXPECT_TRUE(engine.stats().input_quiet) << "nothing heard yet";
  feed(s, 1.0f);
  const LiveStats loud = engine.stats();
  EXPECT_FALSE(loud.input_quiet);
  // The loudest 11.6-ms hop of a click track: below the peak's level, above the level of its mean.
  EXPECT_LT(loud.input_dbfs, 20 * std::log10(peak) + 0.1);
  EXPECT_GT(loud.input_dbfs, 20 * std::log10(peak) - 20);
  feed(s, 1e-4f);  // -80 dB: below the -55 dBFS gate
  const LiveStats faint = engine.stats();
  EXPECT_TRUE(faint.input_quiet);
  EXPECT_NEAR(faint.input_dbfs, loud.input_dbfs - 80, 1.0);
  feed(std::vector<float>(48000 * 2, 0.0f), 1.0f);
  EXPECT_TRUE(engine.stats().input_quiet);
  EXPECT_LT(engine.stats().input_dbfs, -100);
  engine.stop();
}

// A song after digital silence (16-bit dither, -90 dBFS) is tracked from its first sound, as if nothing
// had come before: the tracker starts afresh when the quiet ends, so the dither it heard (which its
// level-free features would take for onsets) leaves nothing behind. Same beats, shifted by the silence.
TEST(LiveAnalyzer, ASongAfterSilenceIsTrackedFromItsFirstSound) {
  const int rate = 44100, hop = 512;
  const auto song = test::click_track(110, 20, 0.3, rate);
  const size_t quiet = 129 * hop;  // 1.5 s, whole hops: the song's hops are the same samples either way
  std::vector<float> late(quiet, 0.0f);
  std::uint32_t seed = 1;
  for (auto& v : late) seed = seed * 1664525u + 1013904223u, v = 3.0e-5f * (static_cast<float>(seed >> 8) / 16777216.0f - 0.5f);
  late.insert(late.end(), song.begin(), song.end());
  const auto beats_of = [&](const std::vector<float>& x) {
    LiveAnalyzerConfig cfg;
    cfg.input_rate = rate;
    LiveEventQueue q;
    LiveAnalyzer an(cfg, q);
    std::vector<MusicEvent> out;
    MusicEvent e;
    for (size_t i = 0; i + hop <= x.size(); i += hop) {
      const float* ch[1] = {&x[i]};
      an.process(ch, 1, hop);
      while (q.pop(e))
        if (e.kind == MusicEvent::Kind::Beat) out.push_back(e);
    }
    return out;
  };
  const auto alone = beats_of(song), after = beats_of(late);
  ASSERT_GT(alone.size(), 25u);
  ASSERT_EQ(after.size(), alone.size());
  const double shift = static_cast<double>(quiet) / rate;
  for (size_t i = 0; i < alone.size(); ++i) {
    EXPECT_NEAR(after[i].time_s - shift, alone[i].time_s, 1e-6) << i;
    EXPECT_EQ(after[i].beat_in_bar, alone[i].beat_in_bar) << i;
  }
}

TEST(LiveEngine, OutputLatencyShowsPosesEarlyWithoutMovingTheBeat) {
  std::vector<double> clicks;
  const auto s = test::click_track(120, 16, 0.4, 48000, &clicks);
  const EngineRun r = run_engine(s, "live-latency", 0.08);
  std::vector<double> err;
  for (const auto& e : r.events)
    if (e["type"] == "keyframe" && e["beat_locked"] == true && e["t"] > 5.0) err.push_back(nearest(clicks, e["t"]));
  ASSERT_GT(err.size(), 5u);
  std::sort(err.begin(), err.end());
  EXPECT_LE(err[err.size() / 2], 0.02);
  // Poses run 80 ms ahead of the audio: 8 more poses than audio time alone would give.
  EXPECT_NEAR(static_cast<double>(r.recorded_frames), 1600.0 + 8.0, 3.0);
}

TEST(LiveEngine, WithoutAudioThePoseStreamStillRuns) {
  // A real-time engine whose source never delivers a period (the device is gone before it started).
  LiveEngineConfig cfg;
  cfg.verbose = false;
  LiveEngine engine(builtin_db(), cfg);
  engine.start();
  const auto& bus = engine.poses();
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  const std::uint64_t n1 = bus.newest();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::uint64_t n2 = bus.newest();
  engine.stop();
  EXPECT_GT(n1, 40u) << "idle poses are published from the wall clock";
  EXPECT_GT(n2, n1 + 15) << "and keep coming";
  PoseFrame f;
  EXPECT_TRUE(bus.read(n2, f));
  EXPECT_FALSE(f.locked);
  // The stream's timestamps step exactly one pose period (10 ms of audio or holdover time).
  PoseFrame prev;
  int steps = 0;
  for (std::uint64_t k = n2 - 100; k < n2; ++k) {
    if (!bus.read(k, prev) || !bus.read(k + 1, f)) continue;
    EXPECT_NEAR(f.t - prev.t, 0.010, 1e-9);
    ++steps;
  }
  EXPECT_GT(steps, 90);
}

TEST(PoseBus, ReadersNeverSeeATornPose) {
  PoseBus bus(40, 8);  // a tiny ring, so the writer laps readers often
  std::atomic<bool> done{false};
  std::atomic<long> good{0}, torn{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 2; ++r)
    readers.emplace_back([&] {
      PoseFrame f;
      while (!done) {
        if (!bus.read_newest(f)) continue;
        const float v = f.joints[0];
        bool same = true;
        for (float x : f.joints) same = same && x == v;
        (same && static_cast<double>(v) == static_cast<double>(f.seq % 100000) && f.t == static_cast<double>(f.seq) ? good : torn)++;
      }
    });
  std::vector<float> data(40 * 7);
  for (std::uint64_t i = 1; i <= 200000; ++i) {
    std::fill(data.begin(), data.end(), static_cast<float>(i % 100000));
    bus.publish(static_cast<double>(i), 120, false, true, 'A', data.data());
  }
  done = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_GT(good.load(), 100);
  PoseFrame f;
  EXPECT_FALSE(bus.read(1, f)) << "an overwritten pose is reported as lost";
  EXPECT_TRUE(bus.read(200000, f));
  EXPECT_EQ(f.segment, 'A');
}

}  // namespace
}  // namespace d2m
