# The batch runner and progress bar, a library of their own so tests can link them.
add_library(cryptomatte_cli_support STATIC batch.cpp progress.cpp)
target_include_directories(cryptomatte_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(cryptomatte_cli_support PRIVATE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)
target_link_libraries(cryptomatte_cli_support PUBLIC cryptomatte::core cryptomatte_command_line fmt::fmt Threads::Threads)

add_executable(cryptomatte_cli
  main.cpp
  command_diff.cpp
  command_encrypt.cpp
  command_extract.cpp
  command_info.cpp
  command_key.cpp
  command_lint.cpp
  command_names.cpp
  command_pick.cpp
  command_preview.cpp
  command_merge.cpp
  command_dataset.cpp
  command_prune.cpp
  command_repack.cpp
  console.cpp
  inputs.cpp
  json_output.cpp
  node_options.cpp
  rank_report.cpp
)
# A unity build, two translation units for the commands: each file would otherwise parse and compile
# CLI11, nlohmann-json and fmt again, which is most of their build time (165 s of CPU on the
# 2-core machine, 33 s as one unit).
set_target_properties(cryptomatte_cli PROPERTIES OUTPUT_NAME cryptomatte UNITY_BUILD ${CRYPTOMATTE_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 8)
target_compile_options(cryptomatte_cli PRIVATE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)
target_compile_definitions(cryptomatte_cli PRIVATE CRYPTOMATTE_VERSION="${PROJECT_VERSION}")
target_link_libraries(cryptomatte_cli PRIVATE cryptomatte_cli_support cryptomatte::core
                      CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
# Only the version macro: linking OpenImageIO would cost every run its library loading.
target_include_directories(cryptomatte_cli PRIVATE
  $<TARGET_PROPERTY:PkgConfig::OIIO,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:OpenEXR::OpenEXR,INTERFACE_INCLUDE_DIRECTORIES>)
install(TARGETS cryptomatte_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
