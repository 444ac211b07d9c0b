# The Qt 6 viewer, tev-style: a Qt-free model over core (model/), and a canvas and a window
# that only draw and wire (app/). Needs qt6-base-dev; colour management is core's (OpenColorIO).
find_package(Qt6 REQUIRED COMPONENTS Widgets Test)

set(_viewer_warnings -Wall -Wextra -Wpedantic $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)

# No Qt in here: the document, loading, colour management and display conversion.
add_library(cryptomatte_viewer_model STATIC
  model/allocator.cpp
  model/display_image.cpp
  model/display_renderer.cpp
  model/frame_cache.cpp
  model/frame_loader.cpp
  model/image_model.cpp
  model/image_source.cpp
  model/manifest_outline.cpp
  model/outline_builder.cpp
  model/pixel_readout.cpp
  model/view_mode.cpp
)
target_include_directories(cryptomatte_viewer_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cryptomatte_viewer_model
  PUBLIC cryptomatte::core Threads::Threads
  PRIVATE fmt::fmt)
target_compile_options(cryptomatte_viewer_model PRIVATE ${_viewer_warnings})

# The widgets, in a library so the tests drive the same window the executable shows.
add_library(cryptomatte_viewer_ui STATIC
  app/frame_slider.cpp app/frame_slider.h
  app/image_canvas.cpp app/image_canvas.h
  app/main_window.cpp app/main_window.h
  app/manifest_panel.cpp app/manifest_panel.h
  app/manifest_tree_model.cpp app/manifest_tree_model.h
  app/text_fit.h
  app/wrapped_text.cpp app/wrapped_text.h
)
set_target_properties(cryptomatte_viewer_ui PROPERTIES AUTOMOC ON)
target_link_libraries(cryptomatte_viewer_ui PUBLIC cryptomatte_viewer_model Qt6::Widgets)
target_compile_options(cryptomatte_viewer_ui PRIVATE ${_viewer_warnings})

set(CRYPTOMATTE_VIEWER_SOURCE_OCIO ${CRYPTOMATTE_SOURCE_OCIO})

add_executable(cryptomatte_viewer app/main.cpp)
set_target_properties(cryptomatte_viewer PROPERTIES OUTPUT_NAME cryptomatte-viewer)
target_link_libraries(cryptomatte_viewer PRIVATE cryptomatte_viewer_ui)
target_compile_definitions(cryptomatte_viewer PRIVATE
  CRYPTOMATTE_VIEWER_VERSION="${PROJECT_VERSION}")
target_compile_options(cryptomatte_viewer PRIVATE ${_viewer_warnings})

install(TARGETS cryptomatte_viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Picking and first-image times on a generated 4K file; run by hand, never by ctest.
if(CRYPTOMATTE_BUILD_BENCHMARKS)
  add_executable(bench_viewer bench_viewer.cpp)
  target_link_libraries(bench_viewer PRIVATE cryptomatte_viewer_ui fmt::fmt)
  add_dependencies(bench_viewer decode_floor cryptomatte_viewer)
  target_compile_definitions(bench_viewer PRIVATE
    CRYPTOMATTE_DECODE_FLOOR="$<TARGET_FILE:decode_floor>"
    CRYPTOMATTE_VIEWER_EXE="$<TARGET_FILE:cryptomatte_viewer>"
    CRYPTOMATTE_VIEWER_SOURCE_OCIO="${CRYPTOMATTE_VIEWER_SOURCE_OCIO}")
  target_compile_options(bench_viewer PRIVATE ${_viewer_warnings})
endif()

if(CRYPTOMATTE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
