#pragma once
// Watching a finished dance: a screenshot at a given time, or interactive playback in sync with the song
// (the audio clock is the master when there is an output device; the wall clock otherwise).
#include <string>

#include "rt/motion_clip.hpp"
#include "viewer_window.hpp"

namespace d2m::viewer {

void save_screenshot(const MotionClip& clip, double at, const std::string& png, WindowOptions options);
// Returns when the user quits or closes the window. `audio` may be empty.
void play(const MotionClip& clip, const std::string& audio, WindowOptions options);

}  // namespace d2m::viewer
