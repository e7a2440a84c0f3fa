#pragma once
// A clip of any rig rewritten on the canonical humanoid (rt/motion/humanoid_retarget): the bones VRM
// and Unity know by name, T-pose rest facing +Z, the source's own proportions and size, in metres.
// What `d2m dance --rig humanoid` writes, so that clips of different rigs import alike.
#include "motion_clip.hpp"

namespace d2m {

MotionClip humanoid_clip(const MotionClip& source);

}  // namespace d2m
