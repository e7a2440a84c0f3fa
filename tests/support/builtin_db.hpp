#pragma once
// The built-in dancer's motion database, built once per test program (it takes a second or two).
#include "offline/motion/motion_library.hpp"

namespace d2m::test {

inline const MotionDatabase& builtin_db() {
  static const MotionDatabase db = builtin_motion_db();
  return db;
}

}  // namespace d2m::test
