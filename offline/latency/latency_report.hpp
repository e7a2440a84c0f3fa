#pragma once
// What `d2m latency` found, as a table, a JSON report and a figure (histograms of the beat errors, the
// callback's share of each period over time).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "latency_analysis.hpp"

namespace d2m {

struct StageLatency {
  std::string name, path;  // path: "beats" or "intensity"
  double ms = 0;
};

struct LatencyResult {
  double sample_rate = 0, duration_s = 0, display_ms = 0;
  int period_frames = 0;
  bool software_loop = false;
  RoundTrip round_trip;
  int capture_latency_frames = 0, playback_latency_frames = 0;  // as JACK reports them
  BeatFigures beats;
  std::vector<double> callback_pct;  // each period's callback time as % of the period
  std::uint64_t xruns = 0;
  bool memory_locked = false;  // as d2m live locks it (rt/core/memory_lock)
  std::vector<StageLatency> stages;
};

nlohmann::json latency_json(const LatencyResult& r);
std::string latency_table(const LatencyResult& r);
void plot_latency(const LatencyResult& r, const std::string& png_path);

}  // namespace d2m
