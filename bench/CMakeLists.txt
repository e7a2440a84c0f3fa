# Speed and latency live here, not in unit tests. Run: build/<dir>/bench/bench_motion_db
find_package(benchmark REQUIRED)
add_executable(bench_motion_db bench_motion_db.cpp)
target_link_libraries(bench_motion_db PRIVATE d2m_offline benchmark::benchmark)
target_compile_definitions(bench_motion_db PRIVATE D2M_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_music bench_music.cpp)
target_link_libraries(bench_music PRIVATE d2m_offline benchmark::benchmark)
