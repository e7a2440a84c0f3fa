#pragma once
// The test signal of `d2m latency`: clicks in 4/4 at known frames, the tempo changing twice (so the
// measurement includes the tracker finding a new tempo, as on a stage), downbeats accented.
#include <cstdint>
#include <string>
#include <vector>

namespace d2m {

struct ClickTrack {
  double rate = 48000;
  std::vector<float> samples;
  std::vector<std::int64_t> clicks;  // onset frame of each click
  std::vector<int> beat_in_bar;      // 1 = downbeat
  std::vector<double> bpm;           // the tempo each click belongs to
  int click_frames = 0;              // length of one click
};

// `seconds` long at `rate`: 0.5 s of silence, then three equal sections at 120, 100 and 136 bpm.
ClickTrack make_click_track(double rate, double seconds);

// The click track as a WAV and its beats (a `.beats` file: time and beat in bar per line), so that the
// same clicks can be run through `d2m live --file` and the benches.
void write_click_track(const ClickTrack& track, const std::string& wav_path);

}  // namespace d2m
