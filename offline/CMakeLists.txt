# offline/: what runs ahead of time, on top of rt/.
add_library(d2m_offline STATIC
  analysis_json.cpp
  bar_beat_tracker.cpp
  bar_repetition_meter.cpp
  chord_change_phase.cpp
  downbeat_phase.cpp
  onset_curve.cpp
  rhythm_training.cpp
  bvh_reader.cpp
  dance_synthesis.cpp
  foot_lock.cpp
  demo_song.cpp
  joint_weights.cpp
  latency/click_track.cpp
  latency/latency_analysis.cpp
  latency/latency_report.cpp
  manifest.cpp
  motion_analysis.cpp
  music_analysis.cpp
  music_plot.cpp
  motion_db_builder.cpp
  motion_library.cpp
  motion_plot.cpp
  png_canvas.cpp
  pose_render.cpp
  procedural_dancer.cpp
  structure.cpp
  bar_structure.cpp
  beat_network/npy.cpp
)
target_link_libraries(d2m_offline PUBLIC d2m_rt nlohmann_json::nlohmann_json PRIVATE PkgConfig::STB ZLIB::ZLIB)

# Analysing a motion library is the slow part of every command's start-up: a Debug build (the sanitizer
# run of the tests) keeps it optimised, as rt/ does for the beat model.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set_source_files_properties(motion_analysis.cpp motion_db_builder.cpp joint_weights.cpp bvh_reader.cpp
    PROPERTIES COMPILE_OPTIONS "-O2")
endif()

# The default motion library travels with the binary: copied beside it at configure time (and installed
# into DATADIR/d2m by the top CMakeLists.txt; rt/core/executable_path.hpp finds either).
file(COPY ${PROJECT_SOURCE_DIR}/data/motions DESTINATION ${PROJECT_BINARY_DIR}/data)

add_subdirectory(serve)
add_subdirectory(cli)
