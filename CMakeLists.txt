# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
project(d2m VERSION 0.1.0 LANGUAGES CXX
  DESCRIPTION "Makes a 3D character dance to music, live and offline")

# d2m: a real-time dance engine. rt/ is the runtime library, offline/ builds on it,
# viewer/ only consumes poses; cli/ is the command line: one `d2m` executable carries every subcommand.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(D2M_WERROR "Treat warnings as errors" OFF)
option(D2M_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(D2M_TSAN "Build with ThreadSanitizer" OFF)
option(D2M_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(D2M_BENCH "Build benchmarks" ON)
option(D2M_TESTS "Build the tests" ON)
# Unity build: each target compiles its files in batches of eight, so the header-only libraries (CLI11,
# nlohmann-json, Eigen, GoogleTest) are parsed once per batch, not once per file; a clean build takes
# 2.5 minutes on 2 cores instead of 6. Turn it off for quicker rebuilds while editing one file.
option(D2M_UNITY_BUILD "Compile each target's files in batches" ON)
set(CMAKE_UNITY_BUILD ${D2M_UNITY_BUILD})

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
# Nothing here reads errno after a math function: without the promise to set it, a square root is one
# instruction and a loop of them vectorises (the spectra's magnitudes), with the same results.
add_compile_options(-fno-math-errno)
if(D2M_WERROR)
  add_compile_options(-Werror)
endif()
if(D2M_SANITIZE)
  # -Wno-maybe-uninitialized: with the sanitizers at -O1, GCC 12 warns inside libstdc++'s <regex>
  # (std::function members of its automaton), a false positive in a system header.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()
if(D2M_TSAN)
  if(D2M_SANITIZE)
    message(FATAL_ERROR "D2M_TSAN and D2M_SANITIZE cannot be combined: ThreadSanitizer runs alone")
  endif()
  # -Wno-tsan: the sequence locks order their stores with fences, which ThreadSanitizer does not model.
  # Every value they guard is itself an atomic, so it still sees every access; it only cannot check
  # the ordering the fences give.
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-tsan)
  add_link_options(-fsanitize=thread)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(AbletonLink REQUIRED CONFIG)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

enable_testing()
include(GNUInstallDirs)

add_subdirectory(rt)
add_subdirectory(offline)
add_subdirectory(viewer)
add_subdirectory(cli)
if(D2M_TESTS)
  add_subdirectory(tests)
endif()
if(D2M_BENCH)
  add_subdirectory(bench)
endif()

# The install: the two executables in bin/, the FFmpeg module in LIBDIR/d2m, the shipped data in
# DATADIR/d2m, found there relative to bin/ (rt/core/executable_path.hpp). The web page is compiled into
# d2m-stage; three.js comes from Debian's libjs-three.
install(TARGETS d2m d2m_stage RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS d2m_ffmpeg LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/d2m)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/d2m)
install(FILES README.md THIRD_PARTY.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME copyright)

# `cpack -G DEB`: a Debian package whose library dependencies dpkg-shlibdeps reads off the binaries.
set(CPACK_PACKAGE_NAME d2m)
set(CPACK_PACKAGE_VENDOR "the d2m authors")
set(CPACK_PACKAGE_CONTACT "the d2m authors")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION sound)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Loaded or served, not linked, so dpkg-shlibdeps cannot see them: three.js for the web page, Mesa's
# drivers for the viewer's OpenGL.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libjs-three, libgl1-mesa-dri")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "jackd2, xvfb, xauth")
include(CPack)
