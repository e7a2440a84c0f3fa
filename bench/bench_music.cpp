// Music analysis speed: one sliding constant-Q hop (the audio-callback cost), one onset push, and the
// full analysis of a 4-minute song as a multiple of real time.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "offline/music/bar_beat_tracker.hpp"
#include "offline/music/onset_curve.hpp"
#include "offline/music/demo_song.hpp"
#include "offline/music/music_analysis.hpp"
#include "rt/live/live_analyzer.hpp"
#include "rt/beat/online_bar_tracker.hpp"
#include "rt/dsp/onset.hpp"

using namespace d2m;

namespace {

void sliding_hop(benchmark::State& st, ConstantQConfig cfg) {
  ConstantQ cq(cfg);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> hop(static_cast<size_t>(cfg.hop)), mags(static_cast<size_t>(cq.bins()));
  for (auto& s : hop) s = u(rng);
  for (auto _ : st) {
    cq.process(hop.data(), mags.data());
    benchmark::DoNotOptimize(mags.data());
  }
  st.counters["hop_samples"] = cfg.hop;
  st.counters["latency_samples"] = cq.latency_samples();
  st.counters["x_realtime"] = benchmark::Counter(cfg.hop / cfg.sample_rate, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_OnsetPush(benchmark::State& st) {
  OnsetDetector od(73);
  std::vector<float> mags(73, 0.1f);
  for (auto _ : st) {
    mags[static_cast<size_t>(st.iterations() % 73)] += 0.01f;
    benchmark::DoNotOptimize(od.push(mags.data()));
  }
}

// The live tracker's work per audio hop (512 samples at 44.1 kHz), on music: what the callback costs.
void BM_OnlineTrackerHop(benchmark::State& st) {
  DemoSongSpec spec;
  spec.rate = 44100;
  const DemoSong song = generate_demo_song(spec);
  OnlineBarTracker tracker;
  MusicEvent e;
  size_t pos = 0;
  for (auto _ : st) {
    if (pos + 512 > song.samples.size()) pos = 0;
    benchmark::DoNotOptimize(tracker.process(&song.samples[pos], &e));
    pos += 512;
  }
  st.counters["x_realtime"] = benchmark::Counter(512 / 44100.0, benchmark::Counter::kIsIterationInvariantRate);
}

// The whole live callback (mix, resample 48 kHz -> 22.05 kHz, tracker, intensity, queue) per period.
void BM_LiveCallback(benchmark::State& st) {
  const int period = static_cast<int>(st.range(0));
  DemoSongSpec spec;
  spec.rate = 48000;
  const DemoSong song = generate_demo_song(spec);
  LiveEventQueue q;
  LiveAnalyzerConfig cfg;
  LiveAnalyzer an(cfg, q);
  MusicEvent e;
  size_t pos = 0;
  for (auto _ : st) {
    if (pos + static_cast<size_t>(period) > song.samples.size()) pos = 0;
    const float* ch = &song.samples[pos];
    an.process(&ch, 1, period);
    while (q.pop(e)) benchmark::DoNotOptimize(e);
    pos += static_cast<size_t>(period);
  }
  st.counters["period_us"] = 1e6 * period / 48000.0;
  st.counters["x_realtime"] = benchmark::Counter(period / 48000.0, benchmark::Counter::kIsIterationInvariantRate);
}

const std::string& four_minute_song() {
  static const std::string path = [] {
    DemoSongSpec spec;
    spec.form.clear();
    for (int i = 0; i < 30; ++i) spec.form.push_back({"ABAC"[i % 4], static_cast<Timbre>(i % 3)});  // 30 x 8 s = 240 s
    const auto p = (std::filesystem::temp_directory_path() / "d2m-bench-4min.wav").string();
    write_demo_song(p, generate_demo_song(spec));
    return p;
  }();
  return path;
}

void BM_AnalyzeFourMinuteSong(benchmark::State& st) {
  const auto& path = four_minute_song();
  double seconds = 0;
  for (auto _ : st) {
    const auto a = analyze_music(path);
    seconds = a.duration_s;
    benchmark::DoNotOptimize(a.beats.data());
  }
  st.counters["audio_s"] = seconds;
  st.counters["x_realtime"] = benchmark::Counter(seconds, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

// The offline beat path's forward pass and trace-back over the demo song's features (40 s), per feature frame.
void BM_ViterbiFrames(benchmark::State& st) {
  const DemoSong song = generate_demo_song(DemoSongSpec{});
  const FluxFeatures f = flux_features_of_samples(song.samples);
  const RhythmModel& model = RhythmModel::builtin();
  const BarPointerSpace space(bar_pointer_config_for(f.frame_rate), model);
  for (auto _ : st) benchmark::DoNotOptimize(bar_pointer_decode(space, model, f.frames).size());
  st.counters["frames"] = static_cast<double>(f.frames.size());
  st.counters["ns_per_frame"] = benchmark::Counter(static_cast<double>(f.frames.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// What every analysis builds before its first frame: the beat path's state space, its decoder, the
// analysis CQT's kernels. On a short clip they are a part of the time worth watching.
void BM_BarPointerSpace(benchmark::State& st) {
  const RhythmModel& model = RhythmModel::builtin();
  for (auto _ : st) {
    const BarPointerSpace space(bar_pointer_config_for(44100.0 / 512), model);
    benchmark::DoNotOptimize(space.arcs().data());
  }
}
void BM_ViterbiConstruct(benchmark::State& st) {
  const RhythmModel& model = RhythmModel::builtin();
  const BarPointerSpace space(bar_pointer_config_for(44100.0 / 512), model);
  for (auto _ : st) {
    BarPointerViterbi viterbi(space, model);
    benchmark::DoNotOptimize(&viterbi);
  }
}
void BM_AnalysisCqtConstruct(benchmark::State& st) {
  for (auto _ : st) {
    ConstantQ cq(analysis_cq_config());
    benchmark::DoNotOptimize(&cq);
  }
}

BENCHMARK(BM_BarPointerSpace)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ViterbiConstruct)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AnalysisCqtConstruct)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(sliding_hop, beat_cqt, beat_cq_config());
BENCHMARK_CAPTURE(sliding_hop, analysis_cqt, analysis_cq_config());
BENCHMARK(BM_ViterbiFrames)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OnsetPush);
BENCHMARK(BM_OnlineTrackerHop);
BENCHMARK(BM_LiveCallback)->Arg(64)->Arg(128)->Arg(256);
BENCHMARK(BM_AnalyzeFourMinuteSong)->Unit(benchmark::kMillisecond)->Iterations(2);

BENCHMARK_MAIN();
