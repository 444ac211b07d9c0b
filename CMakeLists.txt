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
option(CRYPTOMATTE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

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

include(GNUInstallDirs)

add_subdirectory(core)
if(CRYPTOMATTE_BUILD_CLI)
  find_package(CLI11 CONFIG REQUIRED)
  add_subdirectory(cli)
endif()
if(CRYPTOMATTE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
