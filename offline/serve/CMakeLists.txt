# offline/serve: `d2m serve`, the web application, on top of the offline library and cpp-httplib.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The page's files become string literals in web_assets.inc; editing one re-runs this at the next build.
set(D2M_WEB_DIR ${PROJECT_SOURCE_DIR}/viewer/web)
set(D2M_WEB_FILES index.html app.js stage.js avatar.js troupe.js style.css)
set(web_inc "")
foreach(f IN LISTS D2M_WEB_FILES)
  file(READ ${D2M_WEB_DIR}/${f} body)
  string(APPEND web_inc "{\"/${f}\", R\"d2mweb(${body})d2mweb\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${D2M_WEB_DIR}/${f})
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/web_assets.inc.new "${web_inc}")
file(COPY_FILE ${CMAKE_CURRENT_BINARY_DIR}/web_assets.inc.new ${CMAKE_CURRENT_BINARY_DIR}/web_assets.inc ONLY_IF_DIFFERENT)

add_library(d2m_serve STATIC
  dance_job.cpp
  http_server.cpp
  job_process.cpp
  job_runner.cpp
  job_store.cpp
  motion_catalogue.cpp
  web_assets.cpp
)
target_include_directories(d2m_serve PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
# Out of the unity batch, so that d2m serve-job, which needs the rest, does not link cpp-httplib
# (rt/CMakeLists.txt says why).
set_source_files_properties(http_server.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(d2m_serve PUBLIC d2m_offline PRIVATE PkgConfig::HTTPLIB)
