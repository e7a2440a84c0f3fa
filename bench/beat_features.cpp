// Writes what d2m's structure starts from, for the structure methods written in bench/ (the baselines
// of bench/structure_accuracy.py): the beats, their bar positions, the beat-synchronous CQT frames; and
// what d2m makes of them: its sections, and its bar repeats at a grid of bounds on the cut
// (kBarRepeatMaxCut), for the bound's cross-validation. Usage: beat_features SONG OUT.json
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "offline/music_analysis.hpp"
#include "rt/core/error.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: beat_features SONG OUT.json\n");
    return 2;
  }
  try {
    const d2m::MusicAnalysis a = d2m::analyze_music(argv[1]);
    nlohmann::json j;
    j["beats"] = a.beats;
    j["beat_in_bar"] = a.beat_in_bar;
    j["meter"] = a.meter;
    j["bins"] = a.feature_bins;
    auto& rows = j["features"] = nlohmann::json::array();
    const size_t bins = static_cast<size_t>(a.feature_bins);
    for (size_t i = 0; bins && i + bins <= a.beat_features.size(); i += bins)
      rows.push_back(std::vector<float>(a.beat_features.begin() + static_cast<long>(i), a.beat_features.begin() + static_cast<long>(i + bins)));
    j["segments"] = nlohmann::json::array();
    for (const auto& seg : a.segments) j["segments"].push_back({{"start_s", seg.start_s}, {"label", seg.label}});
    for (const double cap : {0.3, 0.4, 0.5, 0.7, 1.0}) {
      auto& bars = j["bars_by_max_cut"][std::to_string(cap).substr(0, 3)] = nlohmann::json::array();
      for (const auto& b : d2m::find_bar_structure(a.structure, a.beat_in_bar, cap).bars)
        bars.push_back({{"start_s", b.start == 0 ? 0.0 : a.beats[static_cast<size_t>(b.start)]}, {"label", b.label}});
    }
    std::ofstream(argv[2]) << j.dump();
  } catch (const d2m::InputError& e) {
    std::fprintf(stderr, "beat_features: %s\n", e.what());
    return 2;
  }
  return 0;
}
