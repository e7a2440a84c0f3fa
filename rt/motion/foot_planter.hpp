#pragma once
// Feet that do not slide, live: the counterpart of offline/dance/foot_lock for the pose stream. Seams hidden
// by fading offsets and the root path carried across pieces move the whole body while a foot is planted
// in the source, so the foot skates (measured on the salsa library: 1.6x the source clips' own skating,
// live and offline alike before any lock). Offline pins each planted interval at its mean position,
// seeing the whole dance; live the future is unknown, so a foot is pinned where it is when its contact
// begins and held there by two-bone IK until the contact ends, and the correction then fades out.
//
// Contacts come from the source clips, found once at construction (the same test as offline: the ankle
// near its lowest point in the clip, barely moving up or down, not stepping) and looked up by source
// frame. apply() allocates nothing.
#include <cstdint>
#include <vector>

#include "leg_ik.hpp"
#include "motion_db.hpp"
#include "pose.hpp"

namespace d2m {

// Looser than offline's (offline/dance/foot_lock): with offline's thresholds the live dancer's feet still
// skated on several songs, and these pin more contacts without stiffening the joints (bench/parameters.md).
struct FootPlanterOptions {
  double max_height = 0.05;     // above the ankle's lowest point in the clip, in skeleton sizes
  double max_vertical = 0.3;    // vertical speed, sizes per second
  double max_horizontal = 0.8;  // horizontal speed beyond which the foot is stepping, not planted
  double min_contact_s = 0.05;  // shorter contacts are not pinned
  double fade_s = 0.08;         // the correction fades out over this after a contact ends
  double max_correction = 0.3;  // sizes: a pin the body has moved farther from than this lets go
};

class FootPlanter {
 public:
  explicit FootPlanter(const MotionDatabase& db, const FootPlanterOptions& options = {});
  // Pins planted feet in `pose`, which plays source time `src_s` of clip `clip`, at stream time `t`
  // (t increasing between calls).
  void apply(double t, int clip, double src_s, Pose& pose);
  int legs() const { return static_cast<int>(legs_.size()); }
  std::uint64_t pins() const { return pins_; }  // contacts pinned so far

 private:
  struct LegState {
    bool pinned = false;
    Eigen::Vector2d pin = Eigen::Vector2d::Zero();      // world x, z of the pinned ankle
    Eigen::Vector2d release = Eigen::Vector2d::Zero();  // the correction when the pin let go
    double released_t = -1e300;
    bool gave_up = false;  // let go within this contact: no new pin until the contact ends
  };
  bool in_contact(int clip, double src_s, size_t leg) const;

  const MotionDatabase& db_;
  FootPlanterOptions opt_;
  double size_ = 1;
  std::vector<Leg> legs_;
  std::vector<std::vector<std::uint8_t>> contact_;  // per clip, per frame: bit l set when leg l is planted
  std::vector<LegState> state_;
  std::vector<Eigen::Vector3d> g_;
  std::vector<Eigen::Quaterniond> r_;
  std::uint64_t pins_ = 0;
};

}  // namespace d2m
