# The viewer's tests: QTest executables under the offscreen platform, run by ctest. They use
# the shipped OCIO config, whatever $OCIO says on the machine running them.
function(cryptomatte_viewer_test name)
  add_executable(${name} ${name}.cpp)
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  cryptomatte_test_optimisation(${name})
  target_link_libraries(${name} PRIVATE cryptomatte_viewer_ui Qt6::Test)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    CRYPTOMATTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CRYPTOMATTE_VIEWER_SOURCE_OCIO="${CRYPTOMATTE_VIEWER_SOURCE_OCIO}"
    CRYPTOMATTE_VIEWER_REFERENCES="${CMAKE_CURRENT_SOURCE_DIR}/ref")
  target_compile_options(${name} PRIVATE ${_viewer_warnings})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen;OCIO=;XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}/runtime")
endfunction()

cryptomatte_viewer_test(test_viewer_model)
cryptomatte_viewer_test(test_viewer_window)
# Files in renderers' layouts (half ranks) from the core tests' synthetic writer.
target_link_libraries(test_viewer_window PRIVATE cryptomatte_test_support)
target_include_directories(test_viewer_window PRIVATE ${PROJECT_SOURCE_DIR}/tests)
cryptomatte_viewer_test(test_viewer_render)
cryptomatte_viewer_test(test_viewer_tree)

# The command line, run as a process: --help without a display, usage errors (exit 2), and
# --screenshot's exit codes.
add_test(NAME viewer_command_line
  COMMAND ${CMAKE_COMMAND}
    -DVIEWER=$<TARGET_FILE:cryptomatte_viewer>
    -DSAMPLE=${PROJECT_SOURCE_DIR}/samples/psyop/cornellBox_CryptoWildcard.0001.exr
    -DNOT_EXR=${PROJECT_SOURCE_DIR}/README.md
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/command_line
    -P ${CMAKE_CURRENT_SOURCE_DIR}/command_line.cmake)
set_tests_properties(viewer_command_line PROPERTIES TIMEOUT 300)
