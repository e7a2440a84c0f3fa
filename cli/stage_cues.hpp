#pragma once
// What a finished song says to the stage show at each moment (viewer/stage_director): the last beat,
// the intensity against the song's own range, and the phrase (the structure's segments).
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "offline/music/music_analysis.hpp"
#include "viewer/stage_director.hpp"

namespace d2m::cli {

inline std::function<viewer::StageCues(double)> song_cues(const MusicAnalysis& a) {
  auto s = std::make_shared<MusicAnalysis>(a);
  // The intensity's range: its 5th to 95th percentile, so one loud hit does not dim the rest.
  double lo = 0, hi = 1;
  if (!a.intensity_curve.empty()) {
    std::vector<double> v = a.intensity_curve;
    std::sort(v.begin(), v.end());
    lo = v[v.size() / 20], hi = std::max(lo + 1.0, v[v.size() - 1 - v.size() / 20]);
  }
  return [s, lo, hi](double t) {
    viewer::StageCues c;
    if (s->silent) return c;
    const auto b = std::upper_bound(s->beats.begin(), s->beats.end(), t);
    if (b != s->beats.begin()) c.beat_age_s = t - *(b - 1);
    if (s->intensity_hop_s > 0 && !s->intensity_curve.empty()) {
      const auto i = static_cast<size_t>(std::clamp(t / s->intensity_hop_s, 0.0, static_cast<double>(s->intensity_curve.size() - 1)));
      c.level = std::clamp((s->intensity_curve[i] - lo) / (hi - lo), 0.0, 1.0);
    }
    // No beat for two seconds: the music has stopped, the show stands still.
    if (c.beat_age_s < 0 || c.beat_age_s > 2.0) c.level = 0;
    for (const MusicSegment& seg : s->segments) c.phrase += seg.start_s > 0.5 && seg.start_s <= t;
    return c;
  };
}

}  // namespace d2m::cli
