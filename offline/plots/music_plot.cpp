#include "music_plot.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "png_canvas.hpp"
#include "rt/core/error.hpp"

namespace d2m {
namespace {

// A square matrix, m(i, j), as a grey image (dark = similar/high), origin at the bottom left as in the paper.
void heatmap(const std::function<float(int, int)>& m, int n, const std::string& title, const std::string& path, bool lower_only) {
  const int cell = std::max(1, 600 / std::max(1, n));
  const int size = cell * n;
  PngCanvas c(size + 40, size + 50);
  float lo = 1e30f, hi = -1e30f;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) lo = std::min(lo, m(i, j)), hi = std::max(hi, m(i, j));
  const float span = hi > lo ? hi - lo : 1.0f;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (lower_only && j > i) continue;
      const float v = (m(i, j) - lo) / span;
      const auto g = static_cast<std::uint8_t>(255.0f * (1.0f - v));
      // row i is time (x), column j is the other time or the lag (y, upwards)
      c.fill_rect(20 + i * cell, 40 + size - (j + 1) * cell, 20 + (i + 1) * cell - 1, 40 + size - j * cell - 1, {g, g, g});
    }
  c.text(20, 8, title, {0, 0, 0});
  c.save_png(path);
}

}  // namespace

void plot_music_analysis(const MusicAnalysis& a, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create folder: " + ec.message());
  const auto& s = a.structure;
  const auto at = [&](const char* name) { return (std::filesystem::path(dir) / name).string(); };
  if (s.frames > 0) {
    heatmap([&](int i, int j) { return s.similarity_at(i, j); }, s.frames, "(a) similarity S(i,j), beats", at("similarity.png"), false);
    heatmap([&](int i, int l) { return s.time_lag_at(i, l); }, s.frames, "(b) time-lag T(i,l): x time, y lag", at("time_lag.png"), true);
    {
      std::vector<std::vector<float>> lags(static_cast<size_t>(s.frames));
      std::vector<float> scratch;
      for (int l = 0; l < s.frames; ++l) s.filtered_lags(l, 1, &lags[static_cast<size_t>(l)], scratch);
      heatmap([&](int i, int l) { return l <= i ? lags[static_cast<size_t>(l)][static_cast<size_t>(i - l)] : 0.0f; }, s.frames,
              "(c) after erosion and dilation", at("time_lag_filtered.png"), true);
    }
    std::vector<float> rep(static_cast<size_t>(s.frames) * s.frames, 0.0f);
    for (const auto& r : s.repetitions)
      for (int i = r.start; i < r.end; ++i) rep[static_cast<size_t>(i) * s.frames + r.lag] = 1.0f;
    heatmap([&](int i, int l) { return rep[static_cast<size_t>(i) * s.frames + l]; }, s.frames, "(d) extracted repetitions", at("repetitions.png"), true);
  }
  // Onsets with beats, first 30 s.
  const double span = std::min(30.0, a.duration_s);
  PngCanvas c(1600, 400);
  float dmax = 1e-9f;
  for (float v : a.onsets.d) dmax = std::max(dmax, v);
  PlotArea area{80, 50, 1570, 340, 0.0, std::max(span, 1e-3), 0.0, static_cast<double>(dmax) * 1.05};
  area.draw_axes(c, "time (s)", "D(t)");
  for (double b : a.beats)
    if (b <= span) c.line(area.px(b), area.top, area.px(b), area.bottom, {230, 120, 120});
  for (double b : a.downbeats)
    if (b <= span) c.line(area.px(b), area.top, area.px(b), area.bottom, {200, 0, 0}, 3);
  for (size_t i = 1; i < a.onsets.d.size(); ++i) {
    const double t0 = a.onsets.time_offset + (i - 1) / a.onsets.frame_rate, t1 = t0 + 1 / a.onsets.frame_rate;
    if (t1 > span) break;
    c.line(area.px(t0), area.py(a.onsets.d[i - 1]), area.px(t1), area.py(a.onsets.d[i]), {40, 90, 200});
  }
  char title[128];
  std::snprintf(title, sizeof title, "onset component D(t) (blue), beats (red), downbeats (dark red); %.1f bpm", a.tempo_bpm);
  c.text(80, 12, title, {0, 0, 0});
  c.save_png(at("onsets.png"));
}

}  // namespace d2m
