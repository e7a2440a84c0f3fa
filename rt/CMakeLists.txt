# rt/: the runtime library. Never includes offline/.
add_library(d2m_rt STATIC
  atomic_file.cpp
  bvh_writer.cpp
  motion_db.cpp
  pose.cpp
  rotation.cpp
  skeleton.cpp
)
target_include_directories(d2m_rt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(d2m_rt PUBLIC Eigen3::Eigen Threads::Threads PRIVATE ZLIB::ZLIB)
