#include "click_track.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>

#include "rt/audio/audio_file.hpp"
#include "rt/core/atomic_file.hpp"

namespace d2m {

ClickTrack make_click_track(double rate, double seconds) {
  ClickTrack t;
  t.rate = rate;
  t.samples.assign(static_cast<size_t>(std::max(0.0, seconds) * rate), 0.0f);
  t.click_frames = static_cast<int>(0.03 * rate);
  // A click: a 2 ms noise burst for a sharp, broadband onset, then a decaying tone (2 kHz on the
  // downbeat, 1.5 kHz otherwise), 30 ms in all.
  std::uint32_t noise = 12345;
  auto add_click = [&](std::int64_t at, bool downbeat) {
    const double f = downbeat ? 2000.0 : 1500.0, gain = downbeat ? 0.8 : 0.6;
    for (int i = 0; i < t.click_frames && at + i < static_cast<std::int64_t>(t.samples.size()); ++i) {
      const double s = i / rate;
      noise = noise * 1664525u + 1013904223u;
      const double burst = s < 0.002 ? ((noise >> 8) / 8388608.0 - 1.0) : 0.0;
      const double tone = std::sin(2 * std::numbers::pi * f * s);
      t.samples[static_cast<size_t>(at + i)] += static_cast<float>(gain * std::exp(-s / 0.008) * (0.5 * burst + tone));
    }
  };
  const double start = 0.5, section = std::max(0.0, seconds - start) / 3.0;
  const double tempi[3] = {120.0, 100.0, 136.0};
  double when = start;
  int beat = 0;
  for (int k = 0; k < 3; ++k) {
    const double period = 60.0 / tempi[k], end = start + section * (k + 1);
    for (; when < end - 1e-9 && when + 0.03 < seconds; when += period, ++beat) {
      const auto at = static_cast<std::int64_t>(std::llround(when * rate));
      const bool down = beat % 4 == 0;
      add_click(at, down);
      t.clicks.push_back(at);
      t.beat_in_bar.push_back(beat % 4 + 1);
      t.bpm.push_back(tempi[k]);
    }
  }
  return t;
}

void write_click_track(const ClickTrack& t, const std::string& wav_path) {
  write_wav_mono(wav_path, t.samples, t.rate);
  const std::string beats = wav_path.substr(0, wav_path.rfind('.')) + ".beats";
  write_file_atomically(beats, [&](std::ostream& o) {
    char line[64];
    for (size_t k = 0; k < t.clicks.size(); ++k) {
      std::snprintf(line, sizeof line, "%.6f %d\n", t.clicks[k] / t.rate, t.beat_in_bar[k]);
      o << line;
    }
  });
}

}  // namespace d2m
