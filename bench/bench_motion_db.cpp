// Motion database: build time and size, and load time beside the peer it replaces (parsing the BVH
// files), for the built-in library and for each skeleton in ../shared/data/mocap when present.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "offline/formats/bvh_reader.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/motion/motion_db.hpp"

namespace fs = std::filesystem;
using namespace d2m;

namespace {

const fs::path kMocap = fs::path(D2M_SOURCE_DIR) / ".." / "shared" / "data" / "mocap";

LibrarySources folder(const std::string& sub) {
  LibrarySources s;
  s.paths = {(kMocap / sub).string()};
  if (sub == "cmu-salsa") s.fps = 60.0;
  return s;
}

std::string db_path(const std::string& name) { return (fs::temp_directory_path() / ("d2m-bench-" + name + ".d2mdb")).string(); }

void BM_BuildBuiltin(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(builtin_motion_db());
}
BENCHMARK(BM_BuildBuiltin)->Unit(benchmark::kMillisecond);

void BM_BuildMocap(benchmark::State& st, std::string sub) {
  if (!fs::exists(kMocap / sub)) return st.SkipWithError("../shared/data/mocap absent");
  MotionDatabase db;
  for (auto _ : st) db = build_motion_db(load_clips(folder(sub)));
  save_motion_db(db_path(sub), db);
  st.counters["MiB"] = static_cast<double>(fs::file_size(db_path(sub))) / (1 << 20);
  size_t frames = 0;
  for (const auto& c : db.clips) frames += static_cast<size_t>(c.frames);
  st.counters["frames"] = static_cast<double>(frames);
  st.counters["transitions"] = static_cast<double>(db.transitions.size());
}

void BM_LoadDb(benchmark::State& st, std::string sub) {
  if (!fs::exists(db_path(sub))) return st.SkipWithError("build benchmark did not run");
  for (auto _ : st) benchmark::DoNotOptimize(load_motion_db(db_path(sub)));
}

// The peer: what loading would cost without a database (parse every BVH, no analysis at all).
void BM_ParseBvhOnly(benchmark::State& st, std::string sub) {
  if (!fs::exists(kMocap / sub)) return st.SkipWithError("../shared/data/mocap absent");
  for (auto _ : st) benchmark::DoNotOptimize(load_clips(folder(sub)));
}

}  // namespace

BENCHMARK_CAPTURE(BM_BuildMocap, salsa, std::string("cmu-salsa"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_BuildMocap, modern, std::string("cmu-modern"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_BuildMocap, bandai, std::string("bandai-nc"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_LoadDb, salsa, std::string("cmu-salsa"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadDb, modern, std::string("cmu-modern"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadDb, bandai, std::string("bandai-nc"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ParseBvhOnly, salsa, std::string("cmu-salsa"))->Unit(benchmark::kMillisecond)->Iterations(2);

BENCHMARK_MAIN();
