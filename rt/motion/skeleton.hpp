#pragma once
// A BVH-style skeleton: joints in depth-first order, each with a parent, a rest offset and the
// channels it animates in file order. Any skeleton is accepted; nothing assumes a standard rig.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace d2m {

enum class Channel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

const char* channel_name(Channel c);
bool is_rotation(Channel c);
// 0, 1, 2 for X, Y, Z.
int channel_axis(Channel c);

struct Joint {
  std::string name;
  int parent = -1;  // index into Skeleton::joints, -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<Channel> channels;
  bool has_end_site = false;
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();
  int first_channel = 0;  // index of this joint's first channel within one frame's values
};

struct Skeleton {
  std::vector<Joint> joints;
  int channel_count = 0;

  // Recomputes Joint::first_channel and channel_count after joints were edited.
  void index_channels();
  int find(const std::string& name) const;  // -1 if absent
  // Names and hierarchy, for refusing to mix skeletons in one library.
  std::string signature() const;
  // Rough scale: the distance from the root to the farthest rest-pose joint (metres or cm alike).
  double rest_height() const;
};

}  // namespace d2m
