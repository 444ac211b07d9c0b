# The conventions both command-line programs share (cryptomatte and cryptomatte-render): exit
# codes and one-line usage errors. Header-only; each program links this, never the other's code.
add_library(cryptomatte_command_line INTERFACE)
target_include_directories(cryptomatte_command_line INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cryptomatte_command_line INTERFACE cryptomatte::core CLI11::CLI11 fmt::fmt)
