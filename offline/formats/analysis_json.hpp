#pragma once
// The music analysis as JSON, the one format `d2m analyze --json` writes and the web page reads.
#include <nlohmann/json.hpp>

#include "offline/music/music_analysis.hpp"

namespace d2m {

nlohmann::ordered_json analysis_json(const MusicAnalysis& a);

}  // namespace d2m
