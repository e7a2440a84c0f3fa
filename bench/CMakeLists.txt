# Speed and latency live here, not in unit tests. Run: build/<dir>/bench/bench_motion_db
find_package(benchmark REQUIRED)
add_executable(bench_motion_db bench_motion_db.cpp)
target_link_libraries(bench_motion_db PRIVATE d2m_offline benchmark::benchmark)
target_compile_definitions(bench_motion_db PRIVATE D2M_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_music bench_music.cpp)
target_link_libraries(bench_music PRIVATE d2m_offline benchmark::benchmark)

# Peer: the Queen Mary tracker from Debian libqm-dsp-dev.
find_library(QM_DSP qm-dsp)
if(QM_DSP)
  add_executable(qm_beats qm_beats.cpp)
  target_include_directories(qm_beats SYSTEM PRIVATE /usr/include/qm-dsp)
  target_link_libraries(qm_beats PRIVATE d2m_rt ${QM_DSP})
endif()

add_executable(dance_metrics dance_metrics.cpp)
target_link_libraries(dance_metrics PRIVATE d2m_offline)

add_executable(live_stream live_stream.cpp)
target_link_libraries(live_stream PRIVATE d2m_offline)


add_executable(beat_features beat_features.cpp)
target_link_libraries(beat_features PRIVATE d2m_offline)

# The viewer's frame rate with the default character (run under Xvfb; see the file).
add_executable(render_speed render_speed.cpp)
target_link_libraries(render_speed PRIVATE d2m_offline d2m_viewer)
