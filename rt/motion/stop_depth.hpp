#pragma once
// How clearly each keyframe of a motion database is a stop: how far the Weight Effort W rises from it on
// the way in (since the keyframe before) and on the way out (until the keyframe after), in units of the
// library's median W. A join of two pieces at a keyframe (a seam, or a clip continuing) puts one piece's
// way in before the next one's way out; if either is shallow, the dance glides through the beat and the
// motion analysis of the dance finds no keyframe there. Used by the offline dance search and the live
// planner alike.
#include <vector>

#include "motion_db.hpp"

namespace d2m {

struct StopDepths {
  std::vector<std::vector<float>> arrive, leave;  // per clip, per keyframe
};

// A clip without W gets depths of 1e3 (never shallow).
StopDepths stop_depths(const MotionDatabase& db);

}  // namespace d2m
