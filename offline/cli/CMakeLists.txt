add_executable(d2m
  main.cpp
  cmd_analyze.cpp
  cmd_beats.cpp
  cmd_builtin.cpp
  cmd_dance.cpp
  cmd_latency.cpp
  cmd_live.cpp
  cmd_view.cpp
  cmd_demo_song.cpp
  cmd_motion_db.cpp
  cmd_motion_plot.cpp
  cmd_rhythm_model.cpp
  cmd_serve.cpp
  cmd_serve_job.cpp
)
target_link_libraries(d2m PRIVATE d2m_offline d2m_serve d2m_viewer CLI11::CLI11)
set_target_properties(d2m PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
