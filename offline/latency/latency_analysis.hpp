#pragma once
// The arithmetic of `d2m latency`, apart from any audio device: the rig's round trip from the clicks
// played and the signal heard back, and d2m's own figures per beat against the clicks as they arrived.
#include <cstdint>
#include <vector>

#include "click_track.hpp"

namespace d2m {

struct Summary {
  double mean = 0, p50 = 0, p90 = 0, p999 = 0, max = 0;
  size_t n = 0;
};
Summary summarize(std::vector<double> values);

struct RoundTrip {
  bool found = false;
  double frames = 0;             // median over the clicks found
  double mean_ms = 0, jitter_ms = 0;  // jitter: standard deviation over the clicks
  std::vector<double> per_click_frames;
};

// Where the clicks came back in `heard` (same frame clock as the clicks were played on): one lag for the
// whole run by correlation over the first clicks (up to `max_lag` frames), then each click's own lag
// near it. Not found when nothing like the clicks came back.
RoundTrip measure_round_trip(const ClickTrack& track, const std::vector<float>& heard, int max_lag);

// A beat event as the engine handled it: the input frame it was emitted at, the beat time it predicts
// (seconds of input), and the time from its emission to its handling on the engine thread.
struct BeatRecord {
  std::int64_t emitted_frame = 0;
  double predicted_s = 0;
  double engine_ms = 0;
};

struct BeatFigures {
  std::vector<double> detection_ms;   // emitted - click heard (negative: announced before it sounds)
  std::vector<double> prediction_ms;  // predicted - click heard
  std::vector<double> pipeline_ms;    // emitted - predicted: detection less the tracker's error, what the stages declare
  std::vector<double> engine_ms;
  int clicks = 0, matched = 0, unmatched_beats = 0;
};

// Each beat matched to the click heard nearest its predicted time, within `tolerance_s`, one beat a click.
BeatFigures match_beats(const ClickTrack& track, double round_trip_frames, const std::vector<BeatRecord>& beats,
                        double tolerance_s = 0.07);

}  // namespace d2m
