#pragma once
// One web job, the same work as `d2m analyze --json --plots` and `d2m dance --variations N --report`:
// the song is analysed once and danced N times. Every result file is written atomically, and the first
// dance is written before the others and before the figures, so it is ready soonest.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "rt/beat/bar_pointer.hpp"
#include "rt/motion/motion_db.hpp"

namespace d2m::serve {

struct DanceJobInput {
  std::filesystem::path dir;   // the job's folder; results go here
  std::string song_file;       // inside dir
  const MotionDatabase* db = nullptr;
  std::uint32_t seed = 1;
  int variations = 1;
  double min_bpm = BarPointerConfig{}.min_bpm, max_bpm = BarPointerConfig{}.max_bpm;  // the tempi the tracker considers
};

// Results: analysis.json, dance-K.bvh and report-K.json for K = 1..N, figures/*.png (Fig. 1 of the first
// dance, Fig. 2 and the onsets of the song). `progress(fraction, stage)` is called as it goes. Throws
// InputError for a song the analysis refuses.
void run_dance_job(const DanceJobInput& in, const std::function<void(double, const char*)>& progress);

}  // namespace d2m::serve
