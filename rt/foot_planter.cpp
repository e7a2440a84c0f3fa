#include "foot_planter.hpp"

#include <algorithm>
#include <cmath>

namespace d2m {
namespace {

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

}  // namespace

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
    const int min_run = std::max(1, static_cast<int>(std::lround(opt_.min_contact_s * clip.fps)));
    for (size_t l = 0; l < legs_.size(); ++l) {
      double low = 1e300;
      for (const auto& p : ankle[l]) low = std::min(low, p.y());
      std::vector<char> on(nf, 0);
      for (size_t f = 1; f + 1 < nf; ++f) {
        const Eigen::Vector3d v = (ankle[l][f + 1] - ankle[l][f - 1]) * (0.5 * clip.fps / size_);
        on[f] = (ankle[l][f].y() - low) / size_ < opt_.max_height && std::abs(v.y()) < opt_.max_vertical &&
                std::hypot(v.x(), v.z()) < opt_.max_horizontal;
      }
      for (size_t a = 0; a < nf;) {
        if (!on[a]) {
          ++a;
          continue;
        }
        size_t b = a;
        while (b + 1 < nf && on[b + 1]) ++b;
        if (static_cast<int>(b - a + 1) >= min_run)
          for (size_t f = a; f <= b; ++f) contact_[c][f] |= static_cast<std::uint8_t>(1u << l);
        a = b + 1;
      }
    }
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
