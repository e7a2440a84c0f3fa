#pragma once
// Test signals with known beats: clicks (an 880 Hz + 110 Hz ping, 60 ms) at given times, swung and
// off-beat accompaniments that draw a beat tracker off the beat, and a score of beats against a grid.
#include <algorithm>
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

// Swung accompaniment with the off-beat louder than the beat, as in boogie-woogie: a soft ping (660 + 165 Hz)
// on each beat and a loud one two thirds of the way to the next.
inline std::vector<float> swung_off_beats(double bpm, double seconds, double first, int rate) {
  std::vector<float> s(static_cast<size_t>(seconds * rate), 0.0f);
  const double period = 60.0 / bpm;
  auto add = [&](double t, double gain) {
    const auto a = static_cast<size_t>(t * rate);
    for (size_t i = 0; i < static_cast<size_t>(0.06 * rate) && a + i < s.size(); ++i)
      s[a + i] += static_cast<float>(gain * std::exp(-static_cast<double>(i) / (0.012 * rate)) *
                                     (std::sin(2 * std::numbers::pi * 660 * i / rate) + std::sin(2 * std::numbers::pi * 165 * i / rate)));
  };
  for (double t = first; t < seconds - period; t += period) add(t, 0.2), add(t + 2 * period / 3, 0.6);
  return s;
}

// Off-beat accents over a kick on the beat: a kick (a sine falling from 110 to 70 Hz) on each beat and a
// loud bright chord (4 ms attack) halfway between.
inline std::vector<float> kick_and_off_beat_chords(double bpm, double seconds, double first, int rate) {
  std::vector<float> s(static_cast<size_t>(seconds * rate), 0.0f);
  const double period = 60.0 / bpm;
  for (double t = first; t < seconds - period; t += period) {
    const auto a = static_cast<size_t>(t * rate), b = static_cast<size_t>((t + period / 2) * rate);
    double phase = 0;
    for (size_t i = 0; i < static_cast<size_t>(0.15 * rate) && a + i < s.size(); ++i) {
      phase += 2 * std::numbers::pi * (70 + 40 * std::exp(-static_cast<double>(i) / (0.03 * rate))) / rate;
      s[a + i] += static_cast<float>(0.5 * std::exp(-static_cast<double>(i) / (0.05 * rate)) * std::sin(phase));
    }
    for (size_t i = 0; i < static_cast<size_t>(0.06 * rate) && b + i < s.size(); ++i) {
      const double e = 0.5 * std::min(1.0, static_cast<double>(i) / (0.004 * rate)) * std::exp(-static_cast<double>(i) / (0.015 * rate));
      for (double f : {523.3, 659.3, 784.0, 1046.5, 2093.0}) s[b + i] += static_cast<float>(e * std::sin(2 * std::numbers::pi * f * i / rate));
    }
  }
  return s;
}

// A band in `meter`: a kick and a new chord (a pad, C F G Am in turn) on every downbeat; on the other
// beats a snare in 4, a short chord stab in 3 (oom-pah-pah); a hi-hat on every eighth. The true beats and downbeats go to `beats` and `downbeats`.
inline std::vector<float> bar_pattern(double bpm, int meter, double seconds, double first, int rate, std::vector<double>* beats = nullptr,
                                      std::vector<double>* downbeats = nullptr, unsigned seed = 1) {
  std::vector<float> s(static_cast<size_t>(seconds * rate), 0.0f);
  const double period = 60.0 / bpm;
  const double roots[4] = {261.6, 349.2, 392.0, 440.0};
  unsigned noise = seed * 2654435761u + 1;
  auto rnd = [&] {
    noise = noise * 1664525u + 1013904223u;
    return static_cast<double>(noise >> 8) / 8388608.0 - 1.0;
  };
  int beat = 0;
  for (double t = first; t < seconds - period; t += period, ++beat) {
    const auto a = static_cast<size_t>(t * rate);
    const bool down = beat % meter == 0;
    if (beats) beats->push_back(t);
    if (down && downbeats) downbeats->push_back(t);
    if (down) {
      double phase = 0;
      for (size_t i = 0; i < static_cast<size_t>(0.15 * rate) && a + i < s.size(); ++i) {
        phase += 2 * std::numbers::pi * (60 + 50 * std::exp(-static_cast<double>(i) / (0.02 * rate))) / rate;
        s[a + i] += static_cast<float>(0.6 * std::exp(-static_cast<double>(i) / (0.06 * rate)) * std::sin(phase));
      }
      const double root = roots[(beat / meter) % 4];
      const size_t len = static_cast<size_t>(meter * period * rate);
      for (size_t i = 0; i < len && a + i < s.size(); ++i) {
        const double e = 0.08 * std::min(1.0, static_cast<double>(i) / (0.01 * rate));
        for (double r : {1.0, 1.26, 1.5}) s[a + i] += static_cast<float>(e * std::sin(2 * std::numbers::pi * root * r * i / rate));
      }
    } else if (meter == 3) {
      const double root = roots[(beat / meter) % 4];
      for (size_t i = 0; i < static_cast<size_t>(0.12 * rate) && a + i < s.size(); ++i) {
        const double e = 0.25 * std::min(1.0, static_cast<double>(i) / (0.003 * rate)) * std::exp(-static_cast<double>(i) / (0.04 * rate));
        for (double r : {2.0, 2.52, 3.0}) s[a + i] += static_cast<float>(e * std::sin(2 * std::numbers::pi * root * r * i / rate));
      }
    } else {
      for (size_t i = 0; i < static_cast<size_t>(0.1 * rate) && a + i < s.size(); ++i)
        s[a + i] += static_cast<float>(0.3 * std::exp(-static_cast<double>(i) / (0.03 * rate)) * rnd());
    }
    for (int h = 0; h < 2; ++h) {
      const auto b = static_cast<size_t>((t + h * period / 2) * rate);
      for (size_t i = 0; i < static_cast<size_t>(0.03 * rate) && b + i < s.size(); ++i)
        s[b + i] += static_cast<float>(0.08 * std::exp(-static_cast<double>(i) / (0.005 * rate)) * rnd());
    }
  }
  return s;
}

// Share of the beats within [from, to] that lie within 40 ms of the grid first + k * period.
inline double share_on_grid(const std::vector<double>& beats, double first, double period, double from, double to) {
  int on = 0, all = 0;
  for (double b : beats) {
    if (b < from || b > to) continue;
    ++all;
    const double phase = std::fmod(b - first + 100 * period, period);
    on += std::min(phase, period - phase) < 0.04;
  }
  return all ? static_cast<double>(on) / all : 0.0;
}

}  // namespace d2m::test
