# rt/: the runtime library. Never includes offline/.
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
pkg_check_modules(JACK REQUIRED IMPORTED_TARGET jack)
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswresample)

# The beat networks built in: the weights in data/beat-network/ become a source file (reconfigured when
# they change), so that d2m needs no file of its own at run time.
foreach(kind offline live)
  set(net_file ${PROJECT_SOURCE_DIR}/data/beat-network/${kind}.txt)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${net_file})
  file(READ ${net_file} D2M_NET_${kind})
endforeach()
configure_file(beat/beat_network_builtin.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/beat_network_builtin.cpp @ONLY)
# Compiled alone: new weights then rebuild one small file, not a batch of the library.
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/beat_network_builtin.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

add_library(d2m_rt STATIC
  core/atomic_file.cpp
  core/executable_path.cpp
  core/memory_lock.cpp
  audio/audio_file.cpp
  audio/audio_player.cpp
  live/beat_selector.cpp
  beat/band_flux.cpp
  beat/bar_pointer.cpp
  beat/beat_change.cpp
  beat/beat_network.cpp
  beat/beat_activation_model.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/beat_network_builtin.cpp
  beat/bar_pointer_filter.cpp
  beat/online_bar_tracker.cpp
  beat/rhythm_model.cpp
  output/bvh_recorder.cpp
  motion/bvh_export.cpp
  motion/bvh_writer.cpp
  dsp/constant_q.cpp
  output/event_log.cpp
  live/energy_sections.cpp
  audio/ffmpeg_loader.cpp
  audio/file_source.cpp
  motion/foot_planter.cpp
  motion/humanoid.cpp
  motion/humanoid_map.cpp
  motion/humanoid_retarget.cpp
  motion/humanoid_clip.cpp
  motion/leg_ik.cpp
  output/osc_output.cpp
  audio/jack_client.cpp
  audio/jack_duplex.cpp
  output/disk_writer.cpp
  output/link_output.cpp
  live/link_source.cpp
  audio/jack_source.cpp
  audio/library_messages.cpp
  live/live_analyzer.cpp
  live/live_engine.cpp
  live/midi_clock_source.cpp
  motion/motion_db.cpp
  live/motion_sequencer.cpp
  live/osc_input.cpp
  dsp/onset.cpp
  live/planner.cpp
  audio/portaudio_devices.cpp
  audio/portaudio_duplex.cpp
  audio/portaudio_source.cpp
  motion/pose.cpp
  motion/rotation.cpp
  motion/skeleton.cpp
  dsp/smoothing.cpp
  live/tap_source.cpp
  motion/stop_depth.cpp
)
target_include_directories(d2m_rt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(d2m_rt PUBLIC Eigen3::Eigen Threads::Threads PkgConfig::KISSFFT ${CMAKE_DL_LIBS}
  PRIVATE ZLIB::ZLIB PkgConfig::SNDFILE PkgConfig::SAMPLERATE PkgConfig::JACK PkgConfig::PORTAUDIO PkgConfig::LIBLO PkgConfig::ALSA Ableton::Link)

# The files that call JACK, PortAudio, ALSA and liblo stay out of the unity batches: batched with the
# others, any offline command that needs one file of a batch would link the whole batch, and with it
# libraries it never uses (d2m links --as-needed: cli/stage_commands.hpp).
set_source_files_properties(audio/jack_client.cpp audio/jack_duplex.cpp audio/jack_source.cpp audio/portaudio_devices.cpp
  audio/portaudio_duplex.cpp audio/portaudio_source.cpp audio/audio_player.cpp audio/library_messages.cpp output/osc_output.cpp
  live/midi_clock_source.cpp live/osc_input.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# FFmpeg's decoder as a module, loaded only when a file needs it (rt/audio/decoded_audio.hpp): beside the
# d2m executable, at the top of the build tree, and found there by the tests and benches too.
add_library(d2m_ffmpeg MODULE audio/ffmpeg_decoder.cpp audio/ffmpeg_module.cpp)
set_target_properties(d2m_ffmpeg PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(d2m_ffmpeg PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(d2m_ffmpeg PRIVATE PkgConfig::FFMPEG)
target_compile_definitions(d2m_rt PRIVATE D2M_FFMPEG_MODULE="$<TARGET_FILE:d2m_ffmpeg>")
# An install (the top CMakeLists.txt) puts the module in LIBDIR/d2m and the data in DATADIR/d2m; the program
# finds both relative to its own folder, so an installed prefix may be moved (rt/core/executable_path.hpp).
file(RELATIVE_PATH d2m_data_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/d2m)
file(RELATIVE_PATH d2m_module_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/d2m)
target_compile_definitions(d2m_rt PRIVATE D2M_DATA_DIR_FROM_BIN="${d2m_data_from_bin}" D2M_MODULE_DIR_FROM_BIN="${d2m_module_from_bin}"
  D2M_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(d2m_rt d2m_ffmpeg)

# The rhythm model's likelihoods clamp before an exponential: the compiler turns such comparisons into
# vector selects only when it may assume that floating-point exceptions are not trapped (d2m never traps).
set_property(SOURCE beat/rhythm_model.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-trapping-math)

# The beat model's inner loops run in the audio callback, and forward kinematics in every motion
# analysis: a Debug build (the sanitizer run of the tests) keeps them optimised so that it still keeps
# up with a real-time JACK server and starts in seconds.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set_source_files_properties(beat/band_flux.cpp beat/bar_pointer.cpp beat/bar_pointer_filter.cpp beat/rhythm_model.cpp beat/beat_network.cpp
    beat/online_bar_tracker.cpp motion/pose.cpp motion/rotation.cpp motion/skeleton.cpp motion/motion_db.cpp
    motion/bvh_export.cpp PROPERTIES COMPILE_OPTIONS "-O2")
  # Again: the line above replaced the file's options.
  set_property(SOURCE beat/rhythm_model.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-trapping-math)
endif()
