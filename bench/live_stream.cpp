// End-to-end measurements of the live engine, in one run:
//   pacing   - a real-time feeder (48 kHz, periods of 64/128/256 frames) drives the engine for 10 s of the
//              demo song; a consumer polls the pose bus and notes when each pose appears. Reports the pose
//              timestamps' step, the publication interval's jitter (p99, max), the callback's CPU time
//              per period (mean, max), the planner's step time, and beat events' lead over the beat.
//   hour     - freewheel through one hour of audio (the demo song looped); resident memory every 10 min.
//   The pacing run can be longer, at one period: `live_stream pacing 600 64` (issue 12's 10 minutes).
// Usage: live_stream [pacing [SECONDS PERIOD]|hour|all]
#include <sys/resource.h>
#include <unistd.h>

#include <time.h>

#include <cstdlib>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "offline/demo_song.hpp"
#include "offline/motion_library.hpp"
#include "rt/live/live_engine.hpp"

using namespace d2m;
using Clock = std::chrono::steady_clock;

namespace {

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

long rss_kib() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, rss = 0;
  in >> pages >> rss;
  return rss * (::sysconf(_SC_PAGESIZE) / 1024);
}

void pacing(const MotionDatabase& db, const DemoSong& song, int period, double seconds) {
  LiveEngineConfig cfg;
  cfg.input_rate = 48000;
  cfg.verbose = false;
  LiveEngine engine(db, cfg);
  engine.start();
  std::atomic<bool> done{false};
  std::vector<double> pub_wall, pub_t;
  std::thread consumer([&] {
    std::uint64_t seen = 0;
    PoseFrame f;
    while (!done) {
      const std::uint64_t n = engine.poses().newest();
      const double now = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
      for (std::uint64_t k = seen + 1; k <= n; ++k)
        if (engine.poses().read(k, f)) pub_wall.push_back(now), pub_t.push_back(f.t);
      seen = n;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  });
  const auto total = static_cast<size_t>(seconds * 48000);
  std::vector<double> cb_us;
  const auto t0 = Clock::now();
  size_t n = 0;
  for (size_t pos = 0; pos + static_cast<size_t>(period) <= total; pos += static_cast<size_t>(period), ++n) {
    const float* ch = &song.samples[pos % (song.samples.size() - static_cast<size_t>(period))];
    // CPU time of this thread, not wall time: a preempted callback is the scheduler's doing, not ours.
    timespec c0{}, c1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    engine.audio(&ch, 1, period);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    cb_us.push_back((c1.tv_sec - c0.tv_sec) * 1e6 + (c1.tv_nsec - c0.tv_nsec) / 1e3);
    std::this_thread::sleep_until(t0 + std::chrono::duration<double>((n + 1) * period / 48000.0));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  done = true;
  consumer.join();
  engine.stop();
  std::vector<double> steps, jitter;
  for (size_t i = 1; i < pub_t.size(); ++i) {
    steps.push_back(pub_t[i] - pub_t[i - 1]);
    jitter.push_back(std::abs((pub_wall[i] - pub_wall[i - 1]) - 0.010) * 1e3);
  }
  double max_step_err = 0;
  for (double s : steps) max_step_err = std::max(max_step_err, std::abs(s - 0.010));
  double cb_mean = 0;
  for (double c : cb_us) cb_mean += c;
  cb_mean /= static_cast<double>(std::max<size_t>(1, cb_us.size()));
  const LiveStats st = engine.stats();
  std::printf("pacing  period %3d (%.2f ms): %zu poses; timestamp step 10 ms, max error %.3g ms; publication interval jitter p50 %.3f ms, "
              "p99 %.3f ms, max %.3f ms; callback CPU mean %.1f us, max %.1f us, p99.9 %.1f us (%.2f%% / %.2f%% of the period); planner step mean %.1f us, "
              "max %.1f us; look-ahead >= %.2f s\n",
              period, period / 48.0, pub_t.size(), max_step_err * 1e3, pct(jitter, 0.5), pct(jitter, 0.99),
              jitter.empty() ? 0.0 : *std::max_element(jitter.begin(), jitter.end()), cb_mean, pct(cb_us, 1.0), pct(cb_us, 0.999),
              100 * cb_mean / (period / 0.048), 100 * pct(cb_us, 1.0) / (period / 0.048), st.planner_mean_us, st.planner_max_us,
              st.min_planned_ahead_s);
}

void hour(const MotionDatabase& db, const DemoSong& song) {
  LiveEngineConfig cfg;
  cfg.input_rate = 48000;
  cfg.freewheel = true;
  cfg.verbose = false;
  LiveEngine engine(db, cfg);
  engine.start();
  const int period = 256;
  const auto total = static_cast<size_t>(3600.0 * 48000);
  const auto t0 = Clock::now();
  std::printf("hour    rss at start %ld KiB\n", rss_kib());
  for (size_t pos = 0, n = 0; pos < total; pos += period, ++n) {
    const float* ch = &song.samples[pos % (song.samples.size() - period)];
    engine.audio(&ch, 1, period);
    engine.wait_caught_up();
    if (pos % (600 * 48000) < period && pos > 0)
      std::printf("hour    %4.0f min of audio: rss %ld KiB\n", static_cast<double>(pos) / 48000 / 60, rss_kib());
  }
  engine.stop();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const LiveStats st = engine.stats();
  std::printf("hour    60 min of audio in %.1f s (%.0fx real time): rss at end %ld KiB; %llu beats, %llu poses, %llu events dropped\n", wall,
              3600 / wall, rss_kib(), static_cast<unsigned long long>(st.beats), static_cast<unsigned long long>(st.poses),
              static_cast<unsigned long long>(st.dropped_events));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  const MotionDatabase db = builtin_motion_db();
  DemoSongSpec spec;
  spec.rate = 48000;
  const DemoSong song = generate_demo_song(spec);
  if (what == "pacing" && argc > 3) {
    const double seconds = std::atof(argv[2]);
    const int period = std::atoi(argv[3]);
    if (!(seconds > 0 && seconds <= 7200) || period < 16 || period > 8192) {
      std::fprintf(stderr, "live_stream: pacing SECONDS (0-7200] PERIOD [16-8192]\n");
      return 2;
    }
    pacing(db, song, period, seconds);
  } else if (what == "pacing" || what == "all") {
    for (int p : {64, 128, 256}) pacing(db, song, p, 10.0);
  }
  if (what == "hour" || what == "all") hour(db, song);
  return 0;
}
