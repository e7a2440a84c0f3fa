#include "png_canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>

#include "rt/core/atomic_file.hpp"
#include "rt/core/error.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb/stb_easy_font.h>
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace d2m {

PngCanvas::PngCanvas(int width, int height, Rgb bg) : w_(width), h_(height), px_(static_cast<size_t>(width * height * 3)) {
  for (size_t i = 0; i < px_.size(); i += 3) px_[i] = bg.r, px_[i + 1] = bg.g, px_[i + 2] = bg.b;
}

void PngCanvas::pixel(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  auto* p = &px_[static_cast<size_t>((y * w_ + x) * 3)];
  p[0] = c.r, p[1] = c.g, p[2] = c.b;
}

Rgb PngCanvas::at(int x, int y) const {
  const auto* p = &px_[static_cast<size_t>((y * w_ + x) * 3)];
  return {p[0], p[1], p[2]};
}

void PngCanvas::fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  for (int y = std::max(0, y0); y <= std::min(h_ - 1, y1); ++y)
    for (int x = std::max(0, x0); x <= std::min(w_ - 1, x1); ++x) pixel(x, y, c);
}

void PngCanvas::line(double x0, double y0, double x1, double y1, Rgb c, int thickness) {
  const double len = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
  const int steps = std::max(1, static_cast<int>(std::ceil(len)));
  const int r = thickness / 2;
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
    const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    if (r == 0) pixel(x, y, c);
    else fill_rect(x - r, y - r, x + r, y + r, c);
  }
}

void PngCanvas::text(int x, int y, const std::string& s, Rgb c, int scale) {
  static char buffer[99999];
  std::string copy = s;
  const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buffer, sizeof buffer);
  const float* v = reinterpret_cast<const float*>(buffer);
  for (int q = 0; q < quads; ++q) {
    // Each quad is 4 vertices of (x, y, z, color) = 16 bytes; easy_font quads are axis-aligned.
    const float* quad = v + q * 16;
    const float qx0 = quad[0], qy0 = quad[1], qx1 = quad[8], qy1 = quad[9];
    fill_rect(x + static_cast<int>(qx0 * scale), y + static_cast<int>(qy0 * scale),
              x + static_cast<int>(qx1 * scale) - 1, y + static_cast<int>(qy1 * scale) - 1, c);
  }
}

void PngCanvas::save_png(const std::string& path) const {
  std::string png;
  auto sink = [](void* ctx, void* data, int size) { static_cast<std::string*>(ctx)->append(static_cast<char*>(data), static_cast<size_t>(size)); };
  if (!stbi_write_png_to_func(sink, &png, w_, h_, 3, px_.data(), w_ * 3)) throw std::runtime_error("PNG encoding failed");
  write_file_atomically(path, [&](std::ostream& o) { o.write(png.data(), static_cast<std::streamsize>(png.size())); });
}

void PlotArea::draw_axes(PngCanvas& c, const std::string& xlabel, const std::string& ylabel) const {
  const Rgb ink{40, 40, 40}, grid{225, 225, 225};
  auto nice_step = [](double range) {
    const double raw = range / 8.0;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (m * p >= raw) return m * p;
    return 10.0 * p;
  };
  char buf[64];
  const double xs = nice_step(x1 - x0), ys = nice_step(y1 - y0);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
    c.line(px(x), top, px(x), bottom, grid);
    std::snprintf(buf, sizeof buf, "%g", x);
    c.text(static_cast<int>(px(x)) - 6, bottom + 6, buf, ink);
  }
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9; y += ys) {
    c.line(left, py(y), right, py(y), grid);
    std::snprintf(buf, sizeof buf, "%g", y);
    c.text(left - 8 - 12 * static_cast<int>(std::string(buf).size()), static_cast<int>(py(y)) - 6, buf, ink);
  }
  c.line(left, bottom, right, bottom, ink, 2);
  c.line(left, top, left, bottom, ink, 2);
  c.text((left + right) / 2 - 6 * static_cast<int>(xlabel.size()), bottom + 26, xlabel, ink);
  c.text(8, top - 22, ylabel, ink);
}

}  // namespace d2m
