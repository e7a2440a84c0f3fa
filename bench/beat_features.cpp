// For the structure methods written in bench/ (the baselines of bench/structure_accuracy.py): d2m
// analyze's JSON, and beside it what its structure starts from (the beat-synchronous CQT frames,
// `features`) and its bar repeats at a grid of bounds on the cut (kBarRepeatMaxCut), for the bound's
// cross-validation. Usage: beat_features SONG OUT.json
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "offline/formats/analysis_json.hpp"
#include "offline/music/music_analysis.hpp"
#include "rt/core/error.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: beat_features SONG OUT.json\n");
    return 2;
  }
  try {
    d2m::MusicAnalysis a = d2m::analyze_music(argv[1]);
    nlohmann::ordered_json j = d2m::analysis_json(a);
    j["bins"] = a.feature_bins;
    auto& rows = j["features"] = nlohmann::ordered_json::array();
    const size_t bins = static_cast<size_t>(a.feature_bins);
    for (size_t i = 0; bins && i + bins <= a.beat_features.size(); i += bins)
      rows.push_back(std::vector<float>(a.beat_features.begin() + static_cast<long>(i), a.beat_features.begin() + static_cast<long>(i + bins)));
    for (const double cap : {0.3, 0.4, 0.5, 0.7, 1.0}) {
      a.bars = d2m::bars_in_time(d2m::find_bar_structure(a.structure, a.beat_in_bar, cap), a.beats);
      j["bars_by_max_cut"][std::to_string(cap).substr(0, 3)] = d2m::analysis_json(a)["bars"];
    }
    std::ofstream(argv[2]) << j.dump();
  } catch (const d2m::InputError& e) {
    std::fprintf(stderr, "beat_features: %s\n", e.what());
    return 2;
  }
  return 0;
}
