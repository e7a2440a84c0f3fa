#pragma once
// Feet that do not slide: finds where each foot is planted in a finished motion (near the lowest point it
// reaches, barely moving up or down) and pins it there with two-bone IK on the leg (hip and knee
// rotations; the foot keeps its world orientation), fading the correction in and out over a few frames.
// Seams blended by offsets make planted feet drift; this holds them through the seam. Legs are found by
// their Unity humanoid names (rt/motion/humanoid_map); a skeleton without recognisable legs is left as it is.
#include "rt/motion/motion_clip.hpp"

namespace d2m {

struct FootLockOptions {
  double max_height = 0.03;      // above the foot's lowest point, in skeleton sizes
  double max_vertical = 0.3;     // vertical speed, sizes per second
  double max_horizontal = 0.8;   // horizontal speed beyond which the foot is stepping, not sliding
  double min_contact_s = 0.08;
  double fade_s = 0.08;
};

struct FootLockReport {
  int legs = 0;          // legs found (0 to 2)
  int contacts = 0;      // planted intervals pinned
  double mean_correction = 0;  // mean horizontal ankle correction while pinned, sizes
};

FootLockReport lock_feet(MotionClip& motion, const FootLockOptions& options = {});

}  // namespace d2m
