#include "smoothing.hpp"

#include <cmath>

namespace d2m {

std::vector<double> gaussian_smooth(const std::vector<double>& x, double sigma) {
  if (sigma <= 0.0 || x.size() < 2) return x;
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> k(static_cast<size_t>(2 * r + 1));
  for (int i = -r; i <= r; ++i) k[static_cast<size_t>(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
  const int n = static_cast<int>(x.size());
  std::vector<double> y(x.size());
  for (int i = 0; i < n; ++i) {
    double s = 0.0, ws = 0.0;
    for (int d = -r; d <= r; ++d) {
      const int t = i + d;
      if (t < 0 || t >= n) continue;  // renormalise at the edges instead of padding
      s += k[static_cast<size_t>(d + r)] * x[static_cast<size_t>(t)];
      ws += k[static_cast<size_t>(d + r)];
    }
    y[static_cast<size_t>(i)] = s / ws;
  }
  return y;
}

}  // namespace d2m
