#pragma once
// A small RGB raster for the figures d2m writes (motion and music plots): lines, rectangles, text
// (stb_easy_font) and PNG output (stb_image_write), nothing more.
#include <cstdint>
#include <string>
#include <vector>

namespace d2m {

struct Rgb {
  std::uint8_t r, g, b;
};

class PngCanvas {
 public:
  PngCanvas(int width, int height, Rgb background = {255, 255, 255});
  int width() const { return w_; }
  int height() const { return h_; }
  void pixel(int x, int y, Rgb c);
  Rgb at(int x, int y) const;
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);
  void line(double x0, double y0, double x1, double y1, Rgb c, int thickness = 1);
  // Text with its top-left corner at (x, y); `scale` enlarges the 6-pixel stb font.
  void text(int x, int y, const std::string& s, Rgb c, int scale = 2);
  void save_png(const std::string& path) const;  // atomic

 private:
  int w_, h_;
  std::vector<std::uint8_t> px_;
};

// Maps data coordinates to a plot rectangle in a canvas, with axes and labels.
struct PlotArea {
  int left, top, right, bottom;
  double x0, x1, y0, y1;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double py(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
  void draw_axes(PngCanvas& c, const std::string& xlabel, const std::string& ylabel) const;
};

}  // namespace d2m
