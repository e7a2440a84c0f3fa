# viewer/: draws poses (GLFW + OpenGL 3.3 core). It consumes poses only: a BVH clip or the live pose bus.
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
find_package(OpenGL REQUIRED)
pkg_check_modules(STB_VIEWER REQUIRED IMPORTED_TARGET stb)
find_package(TinyGLTF REQUIRED)  # Debian's libtinygltf-dev: glTF 2.0 / VRM characters

add_library(d2m_viewer STATIC
  camera.cpp
  character.cpp
  clip_sampler.cpp
  playback.cpp
  pose_feed.cpp
  renderer.cpp
  stage_director.cpp
  troupe.cpp
  viewer_window.cpp
)
target_include_directories(d2m_viewer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(d2m_viewer PUBLIC d2m_rt PRIVATE PkgConfig::GLFW OpenGL::GL PkgConfig::STB_VIEWER TinyGLTF::TinyGLTF)
target_compile_definitions(d2m_viewer PRIVATE D2M_DEFAULT_CHARACTER="${PROJECT_SOURCE_DIR}/data/characters/mannequin.glb")
