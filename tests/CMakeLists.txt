# Unit tests run on data they make themselves; data tests need ../shared/data and live apart.
find_package(GTest REQUIRED)
include(GoogleTest)

function(d2m_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE d2m_offline nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE D2M_BINARY="$<TARGET_FILE:d2m>" D2M_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} d2m)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name} ${D2M_TEST_PROPERTIES})
endfunction()

d2m_test(d2m_unit_tests
  unit/test_bvh_io.cpp
  unit/test_rotation.cpp
  unit/test_motion_analysis.cpp
  unit/test_motion_db.cpp
  unit/test_manifest.cpp
  unit/test_cli.cpp
  unit/test_constant_q.cpp
  unit/test_beats.cpp
  unit/test_music_analysis.cpp
  unit/test_dance.cpp
  unit/test_bar_tracker.cpp
  unit/test_downbeat_phase.cpp
  unit/test_beat_network.cpp
  unit/test_prefaulted_allocator.cpp
  unit/test_memory_lock.cpp
  unit/test_live_engine.cpp
  unit/test_stage_outputs.cpp
  unit/test_foot_lock.cpp
  unit/test_foot_planter.cpp
  unit/test_humanoid.cpp
  unit/test_onset_functions.cpp
  unit/test_jack_cycles.cpp
)
d2m_test(d2m_audio_thread_tests
  unit/test_audio_thread_alloc.cpp
)
# Tests that start real services: a JACK server with the dummy driver (and, for the viewer, Xvfb).
# They judge timing in JACK frames, so they run alone: beside the allocation tests on 2 cores, a
# sanitizer build's JACK clients missed 19 cycles in 16 s and beat frames drifted off the clicks.
# Under the sanitizers, Mesa's software GL driver keeps a few allocations to the end of the process that
# LeakSanitizer would report from every d2m the viewer tests start: leak checking is off for these
# (AddressSanitizer's other checks stay on).
set(D2M_TEST_PROPERTIES RUN_SERIAL TRUE)
if(D2M_SANITIZE)
  list(APPEND D2M_TEST_PROPERTIES ENVIRONMENT ASAN_OPTIONS=detect_leaks=0)
endif()
d2m_test(d2m_service_tests
  integration/test_jack.cpp
  integration/test_viewer.cpp
  integration/test_osc.cpp
  integration/test_serve.cpp
  integration/test_beat_sources.cpp
)
# Compiled apart: the beat sources' tests start their own services, and share no helpers' names with the others.
set_source_files_properties(integration/test_beat_sources.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# The stage picture: the default character and test avatars (written with tinygltf) under Xvfb.
d2m_test(d2m_stage_tests
  integration/test_stage_picture.cpp
)
find_package(TinyGLTF REQUIRED)
pkg_check_modules(JACK_T REQUIRED IMPORTED_TARGET jack)
pkg_check_modules(LIBLO_T REQUIRED IMPORTED_TARGET liblo)
pkg_check_modules(STB_T REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(HTTPLIB_T REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(d2m_service_tests PRIVATE PkgConfig::JACK_T PkgConfig::LIBLO_T PkgConfig::STB_T PkgConfig::HTTPLIB_T)
target_link_libraries(d2m_stage_tests PRIVATE PkgConfig::STB_T TinyGLTF::TinyGLTF)
# A second, independent Ableton Link peer that the Link test starts beside d2m.
add_executable(link_peer support/link_peer.cpp)
target_link_libraries(link_peer PRIVATE Ableton::Link PkgConfig::JACK_T)
add_dependencies(d2m_service_tests link_peer)
target_compile_definitions(d2m_service_tests PRIVATE D2M_LINK_PEER="$<TARGET_FILE:link_peer>")
# A Link peer that leads the session at the tempi it is given, then leaves: d2m follows it.
add_executable(link_lead_peer support/link_lead_peer.cpp)
target_link_libraries(link_lead_peer PRIVATE Ableton::Link PkgConfig::JACK_T)
add_dependencies(d2m_service_tests link_lead_peer)
target_compile_definitions(d2m_service_tests PRIVATE D2M_LINK_LEAD_PEER="$<TARGET_FILE:link_lead_peer>")

# The web page in a real browser (headless Chromium through WebDriver), against its own d2m serve.
add_test(NAME WebApp.PageUploadsPlaysSeeksAndDownloads
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_web_app.py $<TARGET_FILE:d2m>)
set_tests_properties(WebApp.PageUploadsPlaysSeeksAndDownloads PROPERTIES LABELS d2m_browser_tests RUN_SERIAL TRUE TIMEOUT 600)
unset(D2M_TEST_PROPERTIES)
# The beat network's training script, small, and d2m's forward pass against the training framework's.
add_test(NAME BeatNetwork.TrainingCheck
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/beat_network_check.sh $<TARGET_FILE:d2m> ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(BeatNetwork.TrainingCheck PROPERTIES TIMEOUT 300)
d2m_test(d2m_data_tests
  data/test_bvh_importers.cpp
  data/test_humanoid_data.cpp
  data/test_mocap_data.cpp
)

if(D2M_FUZZ)
  # Each target is built from the sources it exercises, not from the whole library: CI's fuzz stage
  # compiles a handful of files instead of all of rt/ and offline/ a second time.
  set(fuzz_motion ${PROJECT_SOURCE_DIR}/rt/motion/skeleton.cpp ${PROJECT_SOURCE_DIR}/rt/motion/pose.cpp
                  ${PROJECT_SOURCE_DIR}/rt/motion/rotation.cpp)
  function(d2m_fuzz name)
    add_executable(${name} ${ARGN})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE Eigen3::Eigen ZLIB::ZLIB nlohmann_json::nlohmann_json)
  endfunction()
  d2m_fuzz(fuzz_bvh_reader fuzz/fuzz_bvh_reader.cpp ${PROJECT_SOURCE_DIR}/offline/formats/bvh_reader.cpp ${fuzz_motion})
  d2m_fuzz(fuzz_motion_db fuzz/fuzz_motion_db.cpp ${PROJECT_SOURCE_DIR}/rt/motion/motion_db.cpp
           ${PROJECT_SOURCE_DIR}/rt/core/atomic_file.cpp ${fuzz_motion})
  d2m_fuzz(fuzz_manifest fuzz/fuzz_manifest.cpp ${PROJECT_SOURCE_DIR}/offline/motion/manifest.cpp)
  pkg_check_modules(FUZZ_AUDIO REQUIRED IMPORTED_TARGET sndfile samplerate libavformat libavcodec libavutil libswresample)
  d2m_fuzz(fuzz_audio_reader fuzz/fuzz_audio_reader.cpp ${PROJECT_SOURCE_DIR}/rt/audio/audio_file.cpp
           ${PROJECT_SOURCE_DIR}/rt/audio/ffmpeg_decoder.cpp ${PROJECT_SOURCE_DIR}/rt/audio/ffmpeg_direct.cpp
           ${PROJECT_SOURCE_DIR}/rt/core/atomic_file.cpp)
  target_link_libraries(fuzz_audio_reader PRIVATE PkgConfig::FUZZ_AUDIO)
endif()

# The licence and documents held to the program, the install, and the source tree's layout (tests/docs,
# tests/install, tests/layout): about the files, not memory or threads, so the sanitizer builds leave them
# to the release build.
if(NOT D2M_SANITIZE AND NOT D2M_TSAN)
  add_subdirectory(docs)
  add_subdirectory(install)
  add_subdirectory(layout)
endif()
