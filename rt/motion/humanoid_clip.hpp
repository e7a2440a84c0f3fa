#pragma once
// A clip of any rig rewritten on the canonical humanoid (rt/motion/humanoid_retarget): the bones VRM
// and Unity know by name, T-pose rest facing +Z, the source's own proportions and size, in metres.
// What `d2m dance --rig humanoid` writes, so that clips of different rigs import alike.
#include "motion_clip.hpp"

namespace d2m {

MotionClip humanoid_clip(const MotionClip& source);

// Onto a given humanoid rig whose joint i is HumanBone i (reference_humanoid): all 22 bones, those the
// source lacks at rest, the hips scaled to the rig's hip height. Clips of different rigs written onto
// one rig share a skeleton, and can make one library.
MotionClip humanoid_clip(const MotionClip& source, const Skeleton& rig);

}  // namespace d2m
