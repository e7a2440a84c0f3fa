#pragma once
// The canonical humanoid every rig is retargeted onto for the stage outputs: the VRM / Unity humanoid
// bone set, in metres, Y up, facing +Z with its left hand towards +X (glTF's axes; VMC's Unity axes are
// these with x mirrored), rest = T-pose. A normalised avatar (VRM, or UniVRM's normalised Unity rig)
// has identity local rotations in that rest, so local rotations of this humanoid can be written
// straight onto it.
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "skeleton.hpp"

namespace d2m {

enum class HumanBone : std::uint8_t {
  Hips, Spine, Chest, UpperChest, Neck, Head,
  LeftShoulder, LeftUpperArm, LeftLowerArm, LeftHand,
  RightShoulder, RightUpperArm, RightLowerArm, RightHand,
  LeftUpperLeg, LeftLowerLeg, LeftFoot, LeftToes,
  RightUpperLeg, RightLowerLeg, RightFoot, RightToes,
};
inline constexpr int kHumanBones = 22;

constexpr int index_of(HumanBone b) { return static_cast<int>(b); }
const char* human_bone_name(HumanBone b);  // Unity HumanBodyBones: "Hips", "LeftUpperArm", ...
// -1 for a name that is not one of the 22.
int human_bone_from_name(const char* name);
// The canonical parent (Hips has none): the spine chain, the shoulders on UpperChest, the legs on Hips.
int human_bone_parent(int b);
// The next bone down the bone's chain (Hips -> Spine -> ... -> Head, shoulders to hands, legs to toes);
// -1 where a chain ends (Head, the hands, the toes).
int human_bone_chain_next(int b);
// VRM 1.0's required bones (hips, spine, head, and the arms and legs to the hands and feet); the
// others may be missing, and a receiver then keeps its own bone at rest.
bool human_bone_required(int b);
// The unit direction from this bone towards the next one down its chain in the T-pose (for the hands,
// head and toes, which end their chains: where the chain would go on). The feet point forward and
// down, towards the balls of the feet.
Eigen::Vector3d human_bone_rest_direction(int b);

// A reference humanoid in that T-pose, in metres, with its hips `hip_height` above the floor (y = 0)
// and an adult's proportions scaled to it. Joint i is HumanBone i; down each chain a bone's offset
// points along its parent's rest direction (the legs and shoulders branch off to the sides). For the
// receivers in tests and for writing the humanoid as BVH.
Skeleton reference_humanoid(double hip_height = 0.93);

}  // namespace d2m
