#include "troupe.hpp"

#include <cmath>

namespace d2m::viewer {

TroupeSampler::TroupeSampler(const std::vector<const MotionClip*>& clips, int dancers, bool unison, double step_s)
    : dancers_(dancers), unison_(unison), step_s_(step_s) {
  for (const MotionClip* c : clips) samplers_.emplace_back(*c);
}

void TroupeSampler::poses_at(double t, std::vector<Pose>& poses, std::vector<bool>& mirror) {
  poses.resize(static_cast<size_t>(dancers_));
  mirror.assign(static_cast<size_t>(dancers_), false);
  const int n = static_cast<int>(samplers_.size());
  for (int i = 0; i < dancers_; ++i) {
    ClipSampler& s = samplers_[static_cast<size_t>(unison_ ? 0 : i % n)];
    double at = t;
    if (!unison_) {
      const int turn = i / n;  // how many dancers before this one share its clip
      const double len = s.duration_s();
      if (turn > 0 && len > 0) at = std::fmod(t + turn * step_s_, len);
      mirror[static_cast<size_t>(i)] = turn % 2 == 1;
    }
    s.pose_at(at, poses[static_cast<size_t>(i)]);
  }
}

}  // namespace d2m::viewer
