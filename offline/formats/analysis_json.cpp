#include "analysis_json.hpp"

namespace d2m {

nlohmann::ordered_json analysis_json(const MusicAnalysis& a) {
  nlohmann::ordered_json j;
  j["duration_s"] = a.duration_s;
  j["sample_rate"] = a.sample_rate;
  j["tempo_bpm"] = a.tempo_bpm;
  j["silent"] = a.silent;
  if (a.silent) j["note"] = "no beats: the signal is silent or has no onsets";
  j["meter"] = a.meter;
  j["beats"] = a.beats;
  j["beat_in_bar"] = a.beat_in_bar;
  j["downbeats"] = a.downbeats;
  j["segments"] = nlohmann::ordered_json::array();
  for (const auto& s : a.segments)
    j["segments"].push_back({{"start_s", s.start_s}, {"end_s", s.end_s}, {"label", s.label}, {"intensity_db", s.intensity_db}});
  j["bars"] = nlohmann::ordered_json::array();
  for (const auto& b : a.bars) j["bars"].push_back({{"start_s", b.start_s}, {"label", b.label}, {"repeats", b.repeats}});
  j["intensity_curve"] = {{"hop_s", a.intensity_hop_s}, {"values", a.intensity_curve}};
  return j;
}

}  // namespace d2m
