add_library(cryptomatte_core
  src/error.cpp
  src/id.cpp
  src/image.cpp
  src/image_io.cpp
  src/layers.cpp
  src/manifest.cpp
  src/matte.cpp
  src/matte_list.cpp
  src/metadata.cpp
  src/file.cpp
  src/pick.cpp
  src/rank_reader.cpp
)
add_library(cryptomatte::core ALIAS cryptomatte_core)
set_target_properties(cryptomatte_core PROPERTIES
  EXPORT_NAME core
  OUTPUT_NAME cryptomatte
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(cryptomatte_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(cryptomatte_core PUBLIC cxx_std_20)
target_compile_options(cryptomatte_core PRIVATE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)
target_link_libraries(cryptomatte_core
  PRIVATE OpenEXR::OpenEXR Imath::Imath nlohmann_json::nlohmann_json fmt::fmt PkgConfig::OIIO
          Threads::Threads)

install(TARGETS cryptomatte_core EXPORT cryptomatteTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/cryptomatte DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

include(CMakePackageConfigHelpers)
set(_cfgdir ${CMAKE_INSTALL_LIBDIR}/cmake/cryptomatte)
install(EXPORT cryptomatteTargets NAMESPACE cryptomatte:: DESTINATION ${_cfgdir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cryptomatteConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cryptomatteConfig.cmake INSTALL_DESTINATION ${_cfgdir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cryptomatteConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cryptomatteConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cryptomatteConfigVersion.cmake
        DESTINATION ${_cfgdir})
