#include "latency_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "offline/plots/png_canvas.hpp"

namespace d2m {

namespace {

nlohmann::json summary_json(const Summary& s, bool p999 = false) {
  nlohmann::json j{{"mean", s.mean}, {"p50", s.p50}, {"p90", s.p90}, {"max", s.max}, {"n", s.n}};
  if (p999) j["p999"] = s.p999;
  return j;
}

double declared_total_ms(const LatencyResult& r) {
  double t = 0;
  for (const auto& s : r.stages)
    if (s.path == "beats") t += s.ms;
  return t;
}

// What to give `d2m live --output-latency`: the display's delay, plus the capture side of the rig (the
// engine hears the room that late; the beat itself is predicted, so detection adds nothing).
double recommended_output_ms(const LatencyResult& r) {
  return r.display_ms + r.capture_latency_frames / r.sample_rate * 1000.0;
}

std::vector<double> round_trip_ms(const LatencyResult& r) {
  std::vector<double> v;
  for (double f : r.round_trip.per_click_frames) v.push_back(f / r.sample_rate * 1000.0);
  return v;
}

}  // namespace

nlohmann::json latency_json(const LatencyResult& r) {
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : r.stages) stages.push_back({{"stage", s.name}, {"path", s.path}, {"ms", s.ms}});
  const Summary det = summarize(r.beats.detection_ms);
  return {
      {"sample_rate", r.sample_rate},
      {"period_frames", r.period_frames},
      {"duration_s", r.duration_s},
      {"loop", r.software_loop ? "software" : "hardware"},
      {"round_trip_ms", [&] {
         nlohmann::json j = summary_json(summarize(round_trip_ms(r)));
         j["jitter"] = r.round_trip.jitter_ms;
         j["frames"] = r.round_trip.frames;
         return j;
       }()},
      {"jack_reported_latency_frames", {{"capture", r.capture_latency_frames}, {"playback", r.playback_latency_frames}}},
      {"detection_ms", summary_json(det)},
      {"prediction_error_ms", summary_json(summarize(r.beats.prediction_ms))},
      {"engine_ms", summary_json(summarize(r.beats.engine_ms))},
      {"beats", {{"clicks", r.beats.clicks}, {"matched", r.beats.matched}, {"unmatched", r.beats.unmatched_beats}}},
      // Detection is the tracker's prediction error plus the pipeline (event emitted - beat it predicts);
      // the stages declare the pipeline.
      {"declared_latency",
       {{"stages", stages},
        {"beats_total_ms", declared_total_ms(r)},
        {"measured_pipeline_ms", summary_json(summarize(r.beats.pipeline_ms))},
        {"measured_detection_mean_ms", det.mean}}},
      {"xruns", r.xruns},
      {"memory_locked", r.memory_locked},
      {"callback_cpu_pct", summary_json(summarize(r.callback_pct), true)},
      {"display_ms", r.display_ms},
      {"recommended_output_latency_ms", recommended_output_ms(r)},
  };
}

std::string latency_table(const LatencyResult& r) {
  std::string out;
  char b[256];
  auto row = [&](const char* name, const Summary& s, const char* unit) {
    std::snprintf(b, sizeof b, "  %-22s %9.2f %9.2f %9.2f %9.2f  %s (%zu)\n", name, s.mean, s.p50, s.p90, s.max, unit, s.n);
    out += b;
  };
  std::snprintf(b, sizeof b, "d2m latency: %.0f Hz, %d frames a period (%.2f ms), %s loop, %.0f s\n", r.sample_rate, r.period_frames,
                r.period_frames / r.sample_rate * 1000.0, r.software_loop ? "software" : "hardware", r.duration_s);
  out += b;
  std::snprintf(b, sizeof b, "  %-22s %9s %9s %9s %9s\n", "", "mean", "p50", "p90", "max");
  out += b;
  row("round trip", summarize(round_trip_ms(r)), "ms");
  std::snprintf(b, sizeof b, "  %-22s %9.3f ms\n", "round-trip jitter", r.round_trip.jitter_ms);
  out += b;
  row("detection", summarize(r.beats.detection_ms), "ms, click heard to beat event (negative: ahead)");
  row("prediction error", summarize(r.beats.prediction_ms), "ms, predicted beat - click heard");
  row("engine", summarize(r.beats.engine_ms), "ms, beat event to the planner");
  const Summary cpu = summarize(r.callback_pct);
  std::snprintf(b, sizeof b, "  %-22s %9.2f p99.9 %6.2f max %6.2f  %% of a period; %llu xruns; memory %slocked\n", "callback", cpu.mean, cpu.p999,
                cpu.max, static_cast<unsigned long long>(r.xruns), r.memory_locked ? "" : "not ");
  out += b;
  std::snprintf(b, sizeof b, "  beats: %d of %d clicks matched, %d beat events off the clicks\n", r.beats.matched, r.beats.clicks,
                r.beats.unmatched_beats);
  out += b;
  out += "  declared, beat path:";
  for (const auto& s : r.stages)
    if (s.path == "beats") {
      std::snprintf(b, sizeof b, " %s %+.2f", s.name.c_str(), s.ms);
      out += b;
    }
  std::snprintf(b, sizeof b, " = %+.2f ms; measured (event - the beat it predicts) mean %+.2f ms; detection = that + prediction error\n",
                declared_total_ms(r), summarize(r.beats.pipeline_ms).mean);
  out += b;
  std::snprintf(b, sizeof b, "  use: d2m live --output-latency %.0f   (display %.0f ms + capture %.2f ms)\n", recommended_output_ms(r), r.display_ms,
                r.capture_latency_frames / r.sample_rate * 1000.0);
  out += b;
  return out;
}

namespace {

void histogram(PngCanvas& c, int top, const std::vector<double>& v, double lo, double hi, const std::string& title, Rgb colour) {
  const int bins = 60;
  std::vector<int> n(bins, 0);
  for (double x : v) n[static_cast<size_t>(std::clamp(static_cast<int>((x - lo) / (hi - lo) * bins), 0, bins - 1))]++;
  const int most = std::max(1, *std::max_element(n.begin(), n.end()));
  PlotArea a{80, top + 30, c.width() - 30, top + 200, lo, hi, 0, most * 1.1};
  a.draw_axes(c, "ms", "beats");
  for (int k = 0; k < bins; ++k)
    c.fill_rect(static_cast<int>(a.px(lo + (hi - lo) * k / bins)) + 1, static_cast<int>(a.py(n[static_cast<size_t>(k)])),
                static_cast<int>(a.px(lo + (hi - lo) * (k + 1) / bins)) - 1, a.bottom, colour);
  c.line(a.px(0), a.top, a.px(0), a.bottom, {0, 0, 0});
  c.text(80, top + 6, title, {0, 0, 0});
}

}  // namespace

void plot_latency(const LatencyResult& r, const std::string& png_path) {
  PngCanvas c(1200, 800);
  auto range = [](const std::vector<double>& v, double pad) {
    double lo = 0, hi = 0;
    for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x);
    return std::pair{lo - pad, hi + pad};
  };
  auto [plo, phi] = range(r.beats.prediction_ms, 5);
  histogram(c, 0, r.beats.prediction_ms, plo, phi, "prediction error: predicted beat - click heard (ms)", {40, 90, 200});
  auto [dlo, dhi] = range(r.beats.detection_ms, 5);
  histogram(c, 240, r.beats.detection_ms, dlo, dhi, "detection: beat event emitted - click heard (ms)", {30, 150, 60});
  const double period_s = r.period_frames / r.sample_rate;
  const double seconds = std::max(1e-3, r.callback_pct.size() * period_s);
  double most = 1;
  for (double p : r.callback_pct) most = std::max(most, p);
  PlotArea a{80, 510, c.width() - 30, 760, 0, seconds, 0, most * 1.1};
  a.draw_axes(c, "time (s)", "% of period");
  for (size_t k = 1; k < r.callback_pct.size(); ++k)
    c.line(a.px((k - 1) * period_s), a.py(r.callback_pct[k - 1]), a.px(k * period_s), a.py(r.callback_pct[k]), {210, 40, 40});
  c.text(80, 486, "the audio callback's time, as % of each period", {0, 0, 0});
  c.save_png(png_path);
}

}  // namespace d2m
