#include "skeleton.hpp"

#include <algorithm>

namespace d2m {

const char* channel_name(Channel c) {
  switch (c) {
    case Channel::Xposition: return "Xposition";
    case Channel::Yposition: return "Yposition";
    case Channel::Zposition: return "Zposition";
    case Channel::Xrotation: return "Xrotation";
    case Channel::Yrotation: return "Yrotation";
    case Channel::Zrotation: return "Zrotation";
  }
  return "?";
}

bool is_rotation(Channel c) {
  return c == Channel::Xrotation || c == Channel::Yrotation || c == Channel::Zrotation;
}

int channel_axis(Channel c) {
  switch (c) {
    case Channel::Xposition:
    case Channel::Xrotation: return 0;
    case Channel::Yposition:
    case Channel::Yrotation: return 1;
    default: return 2;
  }
}

void Skeleton::index_channels() {
  int n = 0;
  for (auto& j : joints) {
    j.first_channel = n;
    n += static_cast<int>(j.channels.size());
  }
  channel_count = n;
}

int Skeleton::find(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

std::string Skeleton::signature() const {
  std::string s;
  for (const auto& j : joints) {
    s += j.name;
    s += '<';
    s += std::to_string(j.parent);
    s += ':';
    for (auto c : j.channels) s += channel_name(c)[0], s += channel_name(c)[1];
    s += ';';
  }
  return s;
}

double Skeleton::rest_height() const {
  std::vector<Eigen::Vector3d> p(joints.size());
  double best = 0.0;
  for (size_t i = 0; i < joints.size(); ++i) {
    const auto& j = joints[i];
    p[i] = (j.parent < 0 ? Eigen::Vector3d::Zero() : p[static_cast<size_t>(j.parent)]) + (j.parent < 0 ? Eigen::Vector3d::Zero() : j.offset);
    best = std::max(best, p[i].norm());
    if (j.has_end_site) best = std::max(best, (p[i] + j.end_site).norm());
  }
  return best;
}

}  // namespace d2m
