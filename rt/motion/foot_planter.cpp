#include "foot_planter.hpp"

#include <algorithm>
#include <cmath>

#include "rt/dsp/smoothing.hpp"

namespace d2m {

FootPlanter::FootPlanter(const MotionDatabase& db, const FootPlanterOptions& o)
    : db_(db), opt_(o), size_(std::max(1e-9, db.skeleton.rest_height())), legs_(find_legs(db.skeleton)), state_(legs_.size()) {
  const size_t nj = db.skeleton.joints.size();
  g_.resize(nj), r_.resize(nj);
  contact_.resize(db.clips.size());
  if (legs_.empty()) return;
  Pose pose;
  pose.resize(nj);
  for (size_t c = 0; c < db.clips.size(); ++c) {
    const DbClip& clip = db.clips[c];
    const auto nf = static_cast<size_t>(clip.frames);
    std::vector<std::vector<Eigen::Vector3d>> ankle(legs_.size(), std::vector<Eigen::Vector3d>(nf));
    for (size_t f = 0; f < nf; ++f) {
      db.pose(static_cast<int>(c), static_cast<int>(f), pose);
      forward_kinematics(db.skeleton, pose, g_, r_);
      for (size_t l = 0; l < legs_.size(); ++l) ankle[l][f] = g_[static_cast<size_t>(legs_[l].ankle)];
    }
    contact_[c].assign(nf, 0);
    for (size_t l = 0; l < legs_.size(); ++l)
      for (const auto& [a, b] : planted_intervals(ankle[l], clip.fps, size_, {opt_.max_height, opt_.max_vertical, opt_.max_horizontal, opt_.min_contact_s}))
        for (size_t f = a; f <= b; ++f) contact_[c][f] |= static_cast<std::uint8_t>(1u << l);
  }
}

bool FootPlanter::in_contact(int clip, double src_s, size_t leg) const {
  const auto& flags = contact_[static_cast<size_t>(clip)];
  if (flags.empty()) return false;
  const long f = std::clamp(std::lround(src_s * db_.clips[static_cast<size_t>(clip)].fps), 0L, static_cast<long>(flags.size()) - 1);
  return (flags[static_cast<size_t>(f)] >> leg) & 1u;
}

void FootPlanter::apply(double t, int clip, double src_s, Pose& pose) {
  if (legs_.empty() || clip < 0 || static_cast<size_t>(clip) >= contact_.size()) return;
  for (size_t l = 0; l < legs_.size(); ++l) {
    forward_kinematics(db_.skeleton, pose, g_, r_);
    const Eigen::Vector3d a = g_[static_cast<size_t>(legs_[l].ankle)];
    const Eigen::Vector2d here(a.x(), a.z());
    LegState& st = state_[l];
    // What is still left of the last release's fade: a new pin starts from it, so nothing jumps.
    const double w = 1.0 - smoothstep((t - st.released_t) / opt_.fade_s);
    const Eigen::Vector2d fading = w * st.release;
    Eigen::Vector2d corr = fading;
    if (!in_contact(clip, src_s, l)) {
      st.gave_up = false;
      if (st.pinned) st.pinned = false, st.release = st.pin - here, st.released_t = t, corr = st.release;
    } else if (!st.gave_up) {
      if (!st.pinned) st.pinned = true, st.pin = here + fading, ++pins_;
      corr = st.pin - here;
      if (corr.norm() > opt_.max_correction * size_)  // the body has moved on: let go, and fade out
        st.pinned = false, st.gave_up = true, st.release = corr, st.released_t = t;
    }
    if (corr.squaredNorm() < 1e-18) continue;
    two_bone_ik(db_.skeleton, legs_[l], Eigen::Vector3d(a.x() + corr.x(), a.y(), a.z() + corr.y()), g_, r_, pose);
  }
}

}  // namespace d2m
