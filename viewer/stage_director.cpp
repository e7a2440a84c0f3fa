#include "stage_director.hpp"

#include <algorithm>
#include <cmath>

namespace d2m::viewer {
namespace {

struct Shot {
  double yaw, pitch, distance;  // distance in body heights
  double push;                  // body heights closer per 10 s of the shot
};
// Front three-quarter, low front, wide side, high back three-quarter, close front: every cut lands on
// a view of the dancer that differs from the last.
constexpr Shot kShots[] = {{0.35, 0.16, 2.3, 0.25}, {-0.25, 0.05, 2.0, 0.3}, {1.2, 0.22, 2.8, 0.2}, {-2.5, 0.35, 2.6, 0.25}, {0.0, 0.1, 1.8, 0.15}};
constexpr int kShotCount = sizeof kShots / sizeof kShots[0];

}  // namespace

void StageDirector::update(const StageCues& c, double dt, OrbitCamera& cam) {
  const double level = std::clamp(c.level, 0.0, 1.0);
  if (!started_ || c.phrase != phrase_) {
    // A phrase boundary: cut to the next shot.
    if (started_) shot_ = (shot_ + 1) % kShotCount;
    phrase_ = c.phrase, started_ = true, push_ = 0;
    cam.yaw = kShots[shot_].yaw, cam.pitch = kShots[shot_].pitch, cam.distance_scale = kShots[shot_].distance;
  }
  // Drift round the dancer and push in, at a pace that follows the music (still in silence).
  const double pace = level * std::max(0.0, dt);
  cam.yaw += 0.06 * pace;
  push_ += pace;
  cam.distance_scale = std::max(1.2, kShots[shot_].distance - kShots[shot_].push * push_ / 10.0);
  // Key light: brighter with the intensity, and a pulse on each heard beat that decays in 0.25 s.
  const double pulse = c.beat_age_s >= 0 ? std::exp(-c.beat_age_s / 0.25) : 0.0;
  gain_ = 0.75 + 0.35 * level + 0.25 * level * pulse;
}

}  // namespace d2m::viewer
