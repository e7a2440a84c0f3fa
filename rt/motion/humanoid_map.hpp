#pragma once
// Unity humanoid bone names (as the VMC protocol wants them) for the joints of an arbitrary BVH skeleton,
// guessed from the joint names: CMU ("LeftUpLeg", "lShldr", "rThigh"), Bandai ("UpperArm_L"), Character
// Creator ("CC_Base_L_Upperarm") and the like. Twist, share, finger, face and other helper bones map to
// nothing; so does anything unrecognised (it is then simply not sent).
#include <string>
#include <vector>

#include "skeleton.hpp"

namespace d2m {

// One entry per joint: the Unity HumanBodyBones name, or "" when the joint has none.
std::vector<std::string> unity_humanoid_names(const Skeleton& skeleton);

}  // namespace d2m
