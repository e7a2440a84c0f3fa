# offline/: what runs ahead of time, on top of rt/.
add_library(d2m_offline STATIC
  formats/analysis_json.cpp
  music/bar_beat_tracker.cpp
  music/bar_repetition_meter.cpp
  music/chord_change_phase.cpp
  music/downbeat_phase.cpp
  music/onset_curve.cpp
  music/rhythm_training.cpp
  formats/bvh_reader.cpp
  dance/dance_synthesis.cpp
  dance/foot_lock.cpp
  music/demo_song.cpp
  motion/joint_weights.cpp
  latency/click_track.cpp
  latency/latency_analysis.cpp
  latency/latency_report.cpp
  motion/manifest.cpp
  motion/motion_analysis.cpp
  music/music_analysis.cpp
  plots/music_plot.cpp
  motion/motion_db_builder.cpp
  motion/motion_library.cpp
  plots/motion_plot.cpp
  plots/png_canvas.cpp
  plots/pose_render.cpp
  motion/procedural_dancer.cpp
  music/structure.cpp
  music/bar_structure.cpp
  formats/npy.cpp
)
target_link_libraries(d2m_offline PUBLIC d2m_rt nlohmann_json::nlohmann_json PRIVATE PkgConfig::STB ZLIB::ZLIB)

# Analysing a motion library is the slow part of every command's start-up: a Debug build (the sanitizer
# run of the tests) keeps it optimised, as rt/ does for the beat model.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set_source_files_properties(motion/motion_analysis.cpp motion/motion_db_builder.cpp motion/joint_weights.cpp formats/bvh_reader.cpp
    PROPERTIES COMPILE_OPTIONS "-O2")
endif()

# The default motion library travels with the binary: copied beside it at configure time (and installed
# into DATADIR/d2m by the top CMakeLists.txt; rt/core/executable_path.hpp finds either).
file(COPY ${PROJECT_SOURCE_DIR}/data/motions DESTINATION ${PROJECT_BINARY_DIR}/data)

add_subdirectory(serve)
