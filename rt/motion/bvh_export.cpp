#include "bvh_export.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "rt/core/error.hpp"

namespace d2m {

namespace {

std::string sanitised(const std::string& name) {
  std::string s;
  for (char c : name) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) s = "j_" + s;
  return s;
}

// The joint's rotation channels in its own order if it has three, ZXY otherwise.
std::vector<Channel> rotation_channels(const Joint& j) {
  std::vector<Channel> r;
  for (Channel c : j.channels)
    if (is_rotation(c)) r.push_back(c);
  if (r.size() == 3) return r;
  return {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
}

}  // namespace

double export_scale(const Skeleton& s, BvhExportOptions::Units units) {
  const bool in_cm = s.rest_height() > 5.0;
  switch (units) {
    case BvhExportOptions::Units::metres:
      return in_cm ? 0.01 : 1.0;
    case BvhExportOptions::Units::centimetres:
      return in_cm ? 1.0 : 100.0;
    case BvhExportOptions::Units::source:
      break;
  }
  return 1.0;
}

Skeleton export_skeleton(const Skeleton& s, const std::vector<bool>& keep, double scale) {
  Skeleton out = s;
  std::set<std::string> used;
  for (size_t i = 0; i < out.joints.size(); ++i) {
    Joint& j = out.joints[i];
    std::string name = sanitised(j.name), unique = name;
    for (int k = 2; used.count(unique); ++k) unique = name + "_" + std::to_string(k);
    used.insert(unique);
    j.name = unique;
    const bool positions = j.parent < 0 || (i < keep.size() && keep[i]);
    std::vector<Channel> ch;
    if (positions) ch = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    for (Channel c : rotation_channels(s.joints[i])) ch.push_back(c);
    j.channels = ch;
    j.offset = positions ? Eigen::Vector3d::Zero() : Eigen::Vector3d(j.offset * scale);
    j.end_site *= scale;
  }
  out.index_channels();
  return out;
}

MotionClip export_clip(const MotionClip& clip, const BvhExportOptions& opt) {
  if (clip.frames <= 0) throw InputError(clip.name + ": no frames to write (a 0-frame BVH breaks importers)");
  const Skeleton& s = clip.skeleton;
  const size_t nj = s.joints.size();
  const double scale = export_scale(s, opt.units);
  std::vector<Pose> poses(static_cast<size_t>(clip.frames));
  for (int f = 0; f < clip.frames; ++f) channels_to_pose(s, clip.frame(f), poses[static_cast<size_t>(f)]);
  // Position channels that never move (beyond a millionth of the body) are part of the skeleton.
  const double eps = 1e-6 * std::max(1e-9, s.rest_height());
  std::vector<bool> keep(nj, false);
  for (size_t j = 0; j < nj; ++j) {
    bool has_positions = false;
    for (Channel c : s.joints[j].channels) has_positions |= !is_rotation(c);
    if (!has_positions) continue;
    for (const Pose& p : poses) {
      if ((p.translation[j] - poses[0].translation[j]).norm() > eps) {
        keep[j] = true;
        break;
      }
    }
  }
  MotionClip out;
  out.name = clip.name;
  out.skeleton = export_skeleton(s, keep, scale);
  for (size_t j = 0; j < nj; ++j)
    if (s.joints[j].parent >= 0 && !keep[j]) out.skeleton.joints[j].offset = poses[0].translation[j] * scale;
  const double fps = opt.fps > 0 ? opt.fps : clip.fps();
  out.frame_time = 1.0 / fps;
  const double duration = (clip.frames - 1) * clip.frame_time;
  out.frames = opt.fps > 0 ? static_cast<int>(std::floor(duration * fps + 1e-9)) + 1 : clip.frames;
  out.values.assign(static_cast<size_t>(out.frames) * static_cast<size_t>(out.skeleton.channel_count), 0.0);
  Pose p;
  p.resize(nj);
  for (int f = 0; f < out.frames; ++f) {
    // The source pose at this frame's time: slerp and lerp between the two frames around it.
    const double src = std::min(static_cast<double>(clip.frames - 1), f * out.frame_time / clip.frame_time);
    const int a = static_cast<int>(std::floor(src)), b = std::min(clip.frames - 1, a + 1);
    const double u = src - a;
    const Pose& pa = poses[static_cast<size_t>(a)];
    const Pose& pb = poses[static_cast<size_t>(b)];
    for (size_t j = 0; j < nj; ++j) {
      p.rotation[j] = u < 1e-12 ? pa.rotation[j] : pa.rotation[j].slerp(u, pb.rotation[j]);
      p.translation[j] = ((1 - u) * pa.translation[j] + u * pb.translation[j]) * scale;
    }
    pose_to_channels(out.skeleton, p, f ? out.frame(f - 1) : nullptr, out.frame(f));
  }
  return out;
}

BvhExportOptions::Units parse_units(const std::string& s) {
  if (s == "source") return BvhExportOptions::Units::source;
  if (s == "m") return BvhExportOptions::Units::metres;
  if (s == "cm") return BvhExportOptions::Units::centimetres;
  throw InputError("--units \"" + s + "\": use m, cm or source");
}

}  // namespace d2m
