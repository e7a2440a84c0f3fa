#pragma once
// Watching a finished dance: a screenshot at a given time, or interactive playback in sync with the song
// (the audio clock is the master when there is an output device; the wall clock otherwise).
#include <string>

#include "rt/motion/motion_clip.hpp"
#include "viewer_window.hpp"

namespace d2m::viewer {

void save_screenshot(const MotionClip& clip, double at, const std::string& png, WindowOptions options);
struct PlaybackReport {
  double played_s = 0;  // the clock's time when playback ended
  std::string clock;    // "the audio output <device> (<host API>)" or "the wall clock"
};

// Returns when the user quits or closes the window, or when the clock reaches `duration_s` (> 0).
// `audio` may be empty.
PlaybackReport play(const MotionClip& clip, const std::string& audio, WindowOptions options, double duration_s = 0);

}  // namespace d2m::viewer
