#pragma once
// Test signals with known beats: clicks (an 880 Hz + 110 Hz ping, 60 ms) at given times.
#include <cmath>
#include <numbers>
#include <vector>

namespace d2m::test {

inline void add_click(std::vector<float>& s, double t, int rate, double gain = 0.5) {
  const auto a = static_cast<size_t>(t * rate);
  for (size_t i = 0; i < static_cast<size_t>(0.06 * rate) && a + i < s.size(); ++i)
    s[a + i] += static_cast<float>(gain * std::exp(-static_cast<double>(i) / (0.012 * rate)) *
                                   (std::sin(2 * std::numbers::pi * 880 * i / rate) + std::sin(2 * std::numbers::pi * 110 * i / rate)));
}

// Clicks at `bpm` from `first` on, over `seconds`; the click times go to `times` if given.
inline std::vector<float> click_track(double bpm, double seconds, double first, int rate, std::vector<double>* times = nullptr) {
  std::vector<float> s(static_cast<size_t>(seconds * rate), 0.0f);
  for (double t = first; t < seconds - 0.06; t += 60.0 / bpm) {
    add_click(s, t, rate);
    if (times) times->push_back(t);
  }
  return s;
}

}  // namespace d2m::test
