cmake_minimum_required(VERSION 3.25)
project(cryptomatte VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Cryptomatte toolkit: decode, key and inspect ranked-ID EXRs")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CRYPTOMATTE_BUILD_CLI "Build the cryptomatte command-line tool" ON)
option(CRYPTOMATTE_BUILD_TESTS "Build the test suite (GoogleTest, ctest)" ON)
option(CRYPTOMATTE_BUILD_RENDERER "Build the reference renderer cryptomatte-render" ON)
# Off by default: ctest never runs them, and the test build is faster without them; scripts/bench
# turns them on.
option(CRYPTOMATTE_BUILD_BENCHMARKS "Build the benchmarks in bench/ (not run by ctest)" OFF)
option(CRYPTOMATTE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# Core and the CLI compile as a few unity translation units (faster builds). The sanitized build
# turns it off, and two ctests keep it honest (tests/unity_check.cmake): every core file compiles
# alone (no include borrowed from a neighbour), and all of core as one unit (no two files' local
# names collide).
option(CRYPTOMATTE_UNITY_BUILD "Compile core and the CLI as unity translation units" ON)
# Hostile input (docs/robustness.md): sanitizers on every target, and the libFuzzer targets of
# tests/fuzz (clang only). One build holds both, the test suite and the fuzzers
# (scripts/build-sanitized), so the library is compiled once for them.
set(CRYPTOMATTE_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
option(CRYPTOMATTE_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(CRYPTOMATTE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CRYPTOMATTE_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT CRYPTOMATTE_SANITIZE)
    set(CRYPTOMATTE_SANITIZE address,undefined)  # fuzzing finds memory errors through ASan
  endif()
endif()
if(CRYPTOMATTE_SANITIZE)
  add_compile_options(-fsanitize=${CRYPTOMATTE_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${CRYPTOMATTE_SANITIZE})
endif()
# Coverage feedback for libFuzzer, only in the libraries the fuzzers drive: tests and tools
# built beside them need none (it costs a third more compile time).
function(cryptomatte_fuzz_coverage target)
  if(CRYPTOMATTE_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(Threads REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
# Debian's OpenImageIO CMake config points at missing paths; pkg-config is sound.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# libdeflate inflates ZIP chunks for core's fast decoder (core/src/chunk_decoder.h).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# OpenColorIO: the display transform hosts show and write frames through (display_transform.h).
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
# zlib deflates the sparse chunks of core's chunk writer (core/src/chunk_writer.h).
find_package(ZLIB REQUIRED)

include(GNUInstallDirs)

add_subdirectory(core)
if(CRYPTOMATTE_BUILD_CLI OR CRYPTOMATTE_BUILD_RENDERER)
  find_package(CLI11 CONFIG REQUIRED)
  add_subdirectory(command_line)
endif()
if(CRYPTOMATTE_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(CRYPTOMATTE_BUILD_RENDERER)
  add_subdirectory(renderer)
endif()
if(CRYPTOMATTE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(CRYPTOMATTE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(TARGET cryptomatte_renderer)
    add_subdirectory(renderer/tests)
  endif()
endif()

# The Python module `cryptomatte` (pybind11 + numpy), a thin host over core like the CLI.
option(CRYPTOMATTE_BUILD_PYTHON "Build the Python module (needs pybind11)" ON)
if(CRYPTOMATTE_BUILD_PYTHON)
  # pybind11 finds Python through CMake's FindPython. On Debian the first python3 on PATH
  # may be another interpreter (pyenv, conda); Debian's numpy and pytest belong to
  # /usr/bin/python3, so default to it unless the user chose one.
  set(PYBIND11_FINDPYTHON ON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the module")
  endif()
  # Python first, quietly: pybind11 would otherwise insist on it (REQUIRED) and stop the
  # configure when only the headers (python3-dev) are missing.
  find_package(Python 3.6 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 or the Python headers not found: the Python module is skipped "
                   "(apt-get install pybind11-dev python3-dev python3-numpy python3-pytest)")
  endif()
endif()

if(CRYPTOMATTE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The Qt 6 viewer `cryptomatte-viewer` (needs qt6-base-dev and libopencolorio-dev).
option(CRYPTOMATTE_BUILD_VIEWER "Build the Qt 6 viewer" ON)
if(CRYPTOMATTE_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()
