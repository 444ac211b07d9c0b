# The reference renderer: a library (so tests and the benchmark drive it directly) and the
# cryptomatte-render command.
find_package(CLI11 CONFIG REQUIRED)

add_library(cryptomatte_renderer STATIC
  src/bvh.cpp
  src/camera.cpp
  src/filter.cpp
  src/filter_integral.cpp
  src/names.cpp
  src/polygon.cpp
  src/progress.cpp
  src/ranking.cpp
  src/render.cpp
  src/sampler.cpp
  src/scanline.cpp
  src/scene.cpp
  src/scene_json.cpp
  src/shape.cpp
  src/tessellate.cpp
  src/tracer.cpp
  src/transform.cpp
)
target_include_directories(cryptomatte_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(cryptomatte_renderer PUBLIC cxx_std_20)
cryptomatte_fuzz_coverage(cryptomatte_renderer)
target_compile_options(cryptomatte_renderer PRIVATE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)
target_link_libraries(cryptomatte_renderer
  PUBLIC cryptomatte::core
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)

add_executable(cryptomatte_render main.cpp)
set_target_properties(cryptomatte_render PROPERTIES OUTPUT_NAME cryptomatte-render)
target_compile_options(cryptomatte_render PRIVATE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)
target_compile_definitions(cryptomatte_render PRIVATE CRYPTOMATTE_VERSION="${PROJECT_VERSION}")
target_link_libraries(cryptomatte_render PRIVATE cryptomatte_renderer cryptomatte_command_line
                      CLI11::CLI11 fmt::fmt OpenEXR::OpenEXR)
install(TARGETS cryptomatte_render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
