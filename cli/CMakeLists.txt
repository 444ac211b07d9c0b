add_executable(cryptomatte_cli
  main.cpp
  command_info.cpp
  command_extract.cpp
  console.cpp
)
set_target_properties(cryptomatte_cli PROPERTIES OUTPUT_NAME cryptomatte)
target_compile_options(cryptomatte_cli PRIVATE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)
target_compile_definitions(cryptomatte_cli PRIVATE CRYPTOMATTE_VERSION="${PROJECT_VERSION}")
target_link_libraries(cryptomatte_cli PRIVATE cryptomatte::core CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json OpenEXR::OpenEXR PkgConfig::OIIO)
install(TARGETS cryptomatte_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
