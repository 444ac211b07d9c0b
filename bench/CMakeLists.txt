# Benchmarks: normal executables, never run by ctest.
find_package(CLI11 CONFIG REQUIRED)

# What Cryptomatte accumulation adds to a beauty-only render of the stress scene.
if(TARGET cryptomatte_renderer)
  add_executable(render_overhead render_overhead.cpp)
  target_compile_definitions(render_overhead PRIVATE
    CRYPTOMATTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(render_overhead PRIVATE cryptomatte_renderer CLI11::CLI11 fmt::fmt)
endif()

# The extraction floor: OpenEXR alone decoding one type's rank channels.
add_executable(decode_floor decode_floor.cpp)
target_link_libraries(decode_floor PRIVATE OpenEXR::OpenEXR CLI11::CLI11 fmt::fmt)

add_executable(bench_manifest bench_manifest.cpp)
target_link_libraries(bench_manifest PRIVATE cryptomatte::core fmt::fmt)

# The phases of an extraction side by side: both decoders, and output writing alone.
add_executable(extract_phases extract_phases.cpp)
target_link_libraries(extract_phases PRIVATE cryptomatte::core CLI11::CLI11 fmt::fmt)
# White-box: it times the EXR layouts of many mattes alone (core/src/output/exr_layouts.h).
target_include_directories(extract_phases PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

# Workloads as real renders are (names 20 to 80 bytes, every name visible, soft edges), written
# by OpenEXR directly: not our renderer, not our writer.
add_executable(make_workload make_workload.cpp)
target_link_libraries(make_workload PRIVATE cryptomatte::core OpenEXR::OpenEXR CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json)
