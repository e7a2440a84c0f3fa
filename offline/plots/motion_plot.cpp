#include "motion_plot.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "png_canvas.hpp"

namespace d2m {

void plot_motion_analysis(const MotionAnalysis& a, double fps, const std::string& title, const std::string& png_path) {
  const int n = static_cast<int>(a.effort.size());
  const double seconds = n / fps;
  // Long clips get wider figures so that individual stops stay visible.
  const int width = std::clamp(static_cast<int>(seconds * 60.0), 1200, 4000);
  PngCanvas c(width, 520);
  // Scale to the 99.5th percentile: one glitch frame should not flatten the whole figure.
  std::vector<double> sorted = a.effort;
  std::sort(sorted.begin(), sorted.end());
  const double wmax = std::max(1e-9, sorted.empty() ? 1.0 : sorted[sorted.size() * 995 / 1000]) * 1.25;
  PlotArea area{90, 60, width - 30, 450, 0.0, std::max(seconds, 1e-3), 0.0, wmax};
  area.draw_axes(c, "time (s)", "W(f) rad/s");
  const Rgb blue{40, 90, 200}, red{210, 40, 40}, green{30, 150, 60};
  for (size_t k = 0; k + 1 < a.keyframes.size(); ++k) {  // intensity: a step between keyframes
    const double y = area.py(a.intensity[k]);
    c.line(area.px(a.keyframes[k] / fps), y, area.px(a.keyframes[k + 1] / fps), y, green, 3);
  }
  for (int f = 1; f < n; ++f)
    c.line(area.px((f - 1) / fps), area.py(std::min(wmax, a.effort[static_cast<size_t>(f - 1)])), area.px(f / fps),
           area.py(std::min(wmax, a.effort[static_cast<size_t>(f)])), blue, 2);
  for (int k : a.keyframes) {
    const double x = area.px(k / fps), y = area.py(a.effort[static_cast<size_t>(k)]);
    c.fill_rect(static_cast<int>(x) - 3, static_cast<int>(y) - 3, static_cast<int>(x) + 3, static_cast<int>(y) + 3, red);
    c.line(x, area.bottom, x, area.bottom - 8, red, 1);
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s   %d keyframes in %.1f s (%.2f per second)", title.c_str(),
                static_cast<int>(a.keyframes.size()), seconds, a.keyframes.size() / std::max(seconds, 1e-9));
  c.text(90, 12, buf, {0, 0, 0});
  c.text(width - 520, 12, "blue: W(f)  red: keyframes  green: intensity", {90, 90, 90});
  c.save_png(png_path);
}

}  // namespace d2m
