// End-to-end measurements of the live engine, in one run:
//   pacing   - a real-time feeder (48 kHz, periods of 64/128/256 frames) drives the engine for 10 s of the
//              demo song; a consumer polls the pose bus and notes when each pose appears. Reports the pose
//              timestamps' step, the publication interval's jitter (p99, max), the callback's CPU time
//              per period (mean, max), the planner's step time, and beat events' lead over the beat.
//   hour     - freewheel through one hour of audio (the demo song looped); resident memory every 10 min.
//   The pacing run can be longer, at one period: `live_stream pacing 600 64` (issue 12's 10 minutes),
//   and at another tempo range (`live_stream pacing 60 64 40 240`: the widest a user may give, whose
//   state space is the largest).
//   Beside the callback, each period also runs a control: fixed arithmetic on a cached buffer, as long
//   as the callback's mean, timed the same way. What stalls the machine (an interrupt's work charged to
//   the running thread, the hypervisor taking the core) stalls the control as often; what the callback
//   itself does only stalls the callback. Memory is locked first, as `d2m live` does.
// Usage: live_stream [pacing [SECONDS PERIOD [MIN_BPM MAX_BPM]]|hour|all]
#include <sys/mman.h>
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

#include "offline/music/bar_beat_tracker.hpp"
#include "offline/music/demo_song.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/core/memory_lock.hpp"
#include "rt/live/live_engine.hpp"

using namespace d2m;
using Clock = std::chrono::steady_clock;

namespace {

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

double thread_cpu_us() {
  timespec c{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c);
  return static_cast<double>(c.tv_sec) * 1e6 + static_cast<double>(c.tv_nsec) / 1e3;
}

// The control's work: a fixed number of passes of a recurrence over 256 floats (1 KiB, always in cache).
float control_work(std::vector<float>& buf, int passes) {
  float acc = 0;
  for (int p = 0; p < passes; ++p)
    for (float& x : buf) x = x * 0.999f + 0.001f, acc += x;
  return acc;
}

long rss_kib() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, rss = 0;
  in >> pages >> rss;
  return rss * (::sysconf(_SC_PAGESIZE) / 1024);
}

void pacing(const MotionDatabase& db, const DemoSong& song, int period, double seconds, double min_bpm, double max_bpm) {
  LiveEngineConfig cfg;
  cfg.input_rate = 48000;
  cfg.verbose = false;
  cfg.min_bpm = min_bpm;
  cfg.max_bpm = max_bpm;
  LiveEngine engine(db, cfg);
  const MemoryLock memory = lock_process_memory();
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
  std::vector<double> cb_us, control_us;
  std::vector<float> control_buf(256, 0.5f);
  volatile float control_sink = 0;
  // The control's length: passes per microsecond measured once, matched to the callback's mean over the
  // first two seconds; the control is timed from then on.
  double passes_per_us = 0;
  {
    const double c0 = thread_cpu_us();
    control_sink = control_sink + control_work(control_buf, 20000);
    passes_per_us = 20000 / std::max(1.0, thread_cpu_us() - c0);
  }
  const size_t calibrate_at = static_cast<size_t>(2.0 * 48000 / period);
  int control_passes = 0;
  const auto t0 = Clock::now();
  size_t n = 0;
  for (size_t pos = 0; pos + static_cast<size_t>(period) <= total; pos += static_cast<size_t>(period), ++n) {
    const float* ch = &song.samples[pos % (song.samples.size() - static_cast<size_t>(period))];
    // CPU time of this thread, not wall time: a preempted callback is the scheduler's doing, not ours.
    const double c0 = thread_cpu_us();
    engine.audio(&ch, 1, period);
    cb_us.push_back(thread_cpu_us() - c0);
    if (n == calibrate_at) {
      double mean = 0;
      for (double c : cb_us) mean += c;
      control_passes = std::max(1, static_cast<int>(std::lround(passes_per_us * mean / static_cast<double>(cb_us.size()))));
    }
    if (control_passes > 0) {
      const double k0 = thread_cpu_us();
      control_sink = control_sink + control_work(control_buf, control_passes);
      control_us.push_back(thread_cpu_us() - k0);
    }
    std::this_thread::sleep_until(t0 + std::chrono::duration<double>((n + 1) * period / 48000.0));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  done = true;
  consumer.join();
  engine.stop();
  if (memory.locked) munlockall();  // the hour's resident memory is measured unlocked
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
  const double period_us = period / 0.048;
  const auto over = [&](const std::vector<double>& v, size_t from) {
    return std::count_if(v.begin() + static_cast<std::ptrdiff_t>(std::min(from, v.size())), v.end(), [&](double c) { return c > 0.1 * period_us; });
  };
  double control_mean = 0;
  for (double c : control_us) control_mean += c;
  control_mean /= static_cast<double>(std::max<size_t>(1, control_us.size()));
  std::printf("pacing  period %3d tempo range %.0f-%.0f bpm; %s\n", period, min_bpm, max_bpm, memory.detail.c_str());
  std::printf("pacing  period %3d control (fixed work as long as the callback's mean, after it in each period): mean %.1f us, p99.9 %.1f us, max %.1f us "
              "(%.2f%% / %.2f%% of the period); periods over 10%% since the control started: callback %td, control %td of %zu\n",
              period, control_mean, pct(control_us, 0.999), pct(control_us, 1.0), 100 * pct(control_us, 0.999) / period_us,
              100 * pct(control_us, 1.0) / period_us, over(cb_us, calibrate_at + 1), over(control_us, 0), control_us.size());
  bool first = true;
  for (size_t i = 0, shown = 0; i < cb_us.size() && shown < 12; ++i) {
    if (cb_us[i] <= 0.1 * period_us) continue;
    if (first) std::printf("pacing  period %3d callbacks over 10%%:", period), first = false;
    std::printf(" %.0f us at %.2f s;", cb_us[i], static_cast<double>(i) * period / 48000), ++shown;
  }
  if (!first) std::printf("\n");
  // The slowest few wherever they fell (the list above stops at the first dozen).
  std::vector<size_t> order(cb_us.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const size_t top = std::min<size_t>(5, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(top), order.end(), [&](size_t a, size_t b) { return cb_us[a] > cb_us[b]; });
  std::printf("pacing  period %3d slowest callbacks:", period);
  for (size_t k = 0; k < top; ++k) std::printf(" %.0f us at %.2f s;", cb_us[order[k]], static_cast<double>(order[k]) * period / 48000);
  std::printf("\n");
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
  const LiveEngineConfig defaults;
  if (what == "pacing" && argc > 3) {
    const double seconds = std::atof(argv[2]);
    const int period = std::atoi(argv[3]);
    const double min_bpm = argc > 5 ? std::atof(argv[4]) : defaults.min_bpm;
    const double max_bpm = argc > 5 ? std::atof(argv[5]) : defaults.max_bpm;
    const std::string range_problem = tempo_range_problem(min_bpm, max_bpm);
    if (!(seconds > 0 && seconds <= 7200) || period < 16 || period > 8192 || !range_problem.empty()) {
      std::fprintf(stderr, "live_stream: pacing SECONDS (0-7200] PERIOD [16-8192] [MIN_BPM MAX_BPM] %s\n", range_problem.c_str());
      return 2;
    }
    pacing(db, song, period, seconds, min_bpm, max_bpm);
  } else if (what == "pacing" || what == "all") {
    for (int p : {64, 128, 256}) pacing(db, song, p, 10.0, defaults.min_bpm, defaults.max_bpm);
  }
  if (what == "hour" || what == "all") hour(db, song);
  return 0;
}
