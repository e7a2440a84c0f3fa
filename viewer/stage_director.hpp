#pragma once
// The show on the stage: the camera drifts slowly round the dancer and changes shot (a cut to another
// angle, or a slow push-in) at each phrase boundary; the key light pulses on each beat and follows the
// music's intensity. It moves only on what was heard: no beats, no pulse; silence (level 0), no drift.
#include <cstdint>

#include "camera.hpp"

namespace d2m::viewer {

struct StageCues {
  double beat_age_s = -1;  // since the last heard beat; < 0: none heard yet
  double level = 0;        // the music's intensity, 0 (silence) .. 1 (the song's loudest)
  long phrase = 0;         // counts phrase boundaries (segments offline, every 8 bars live)
};

class StageDirector {
 public:
  // `dt`: seconds since the last frame (0: a jump, the shot is taken as it is).
  void update(const StageCues& cues, double dt, OrbitCamera& camera);
  double light_gain() const { return gain_; }  // the key light's multiplier, about 0.75 .. 1.35
  int shot() const { return shot_; }

 private:
  long phrase_ = 0;
  int shot_ = 0;
  double push_ = 0;   // seconds into the current shot (its push-in)
  double gain_ = 1.0;
  bool started_ = false;
};

}  // namespace d2m::viewer
