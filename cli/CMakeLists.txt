# d2m: the offline commands, linked --as-needed so that it loads only the libraries they use.
add_executable(d2m
  main.cpp
  stage_commands.cpp
  builtin_files.cpp
  cmd_analyze.cpp
  cmd_beats.cpp
  cmd_builtin.cpp
  cmd_dance.cpp
  cmd_demo_song.cpp
  cmd_motion_db.cpp
  cmd_motion_plot.cpp
  cmd_rhythm_model.cpp
  cmd_beat_network.cpp
  cmd_serve_job.cpp
)
target_link_libraries(d2m PRIVATE d2m_offline d2m_serve CLI11::CLI11)
target_link_options(d2m PRIVATE LINKER:--as-needed)
set_target_properties(d2m PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# d2m-stage: the stage commands (stage_commands.hpp), beside d2m, which hands them over.
add_executable(d2m_stage
  stage_main.cpp
  stage_commands.cpp
  builtin_files.cpp
  cmd_demo.cpp
  cmd_latency.cpp
  cmd_live.cpp
  cmd_serve.cpp
  cmd_view.cpp
)
target_link_libraries(d2m_stage PRIVATE d2m_offline d2m_serve d2m_viewer CLI11::CLI11)
set_target_properties(d2m_stage PROPERTIES OUTPUT_NAME d2m-stage RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(d2m d2m_stage)
