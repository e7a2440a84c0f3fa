# rt/: the runtime library. Never includes offline/.
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)

add_library(d2m_rt STATIC
  atomic_file.cpp
  audio_file.cpp
  bvh_writer.cpp
  constant_q.cpp
  motion_db.cpp
  onset.cpp
  online_beat_tracker.cpp
  pose.cpp
  rotation.cpp
  skeleton.cpp
  smoothing.cpp
)
target_include_directories(d2m_rt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(d2m_rt PUBLIC Eigen3::Eigen Threads::Threads PkgConfig::KISSFFT
  PRIVATE ZLIB::ZLIB PkgConfig::SNDFILE PkgConfig::SAMPLERATE)
