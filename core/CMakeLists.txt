add_library(cryptomatte_core
  src/accelerators.cpp
  src/coco_rle.cpp
  src/colour_layers.cpp
  src/coverage_stats.cpp
  src/dataset.cpp
  src/diff.cpp
  src/display_transform.cpp
  src/error.cpp
  src/extract.cpp
  src/file.cpp
  src/frame.cpp
  src/huge_pages.cpp
  src/id.cpp
  src/image.cpp
  src/labels.cpp
  src/layers.cpp
  src/lint.cpp
  src/matte.cpp
  src/matte_list.cpp
  src/metadata.cpp
  src/near_names.cpp
  src/node.cpp
  src/nuke_node.cpp
  src/parallel.cpp
  src/parameters.cpp
  src/pick.cpp
  src/preview.cpp
  src/rank_image.cpp
  src/sequence.cpp
  src/type_name.cpp
  src/zeroed_floats.cpp
  # EXR bytes: OpenEXRCore contexts, chunk decoding and writing, compression facts.
  src/exr/chunk_compress.cpp
  src/exr/chunk_decoder.cpp
  src/exr/chunk_table.cpp
  src/exr/chunk_writer.cpp
  src/exr/compression.cpp
  src/exr/core_context.cpp
  src/exr/exr_access.cpp
  src/exr/part_headers.cpp
  src/exr/rank_reader.cpp
  src/exr/scanline_writer.cpp
  # Manifests: parsing, the name and ID index, sidecars.
  src/manifest/manifest.cpp
  src/manifest/manifest_parse.cpp
  src/manifest/manifest_tree.cpp
  src/manifest/sidecar.cpp
  src/nodes/decryptomatte.cpp
  src/nodes/encryptomatte.cpp
  src/nodes/keyer.cpp
  src/nodes/preview_node.cpp
  # Outputs: image files, Cryptomatte EXRs, the routes of write_decrypt, the OpenImageIO plugin,
  # atomic writes, interrupts.
  src/output/dataset_writer.cpp
  src/output/decrypt_channels.cpp
  src/output/decrypt_files.cpp
  src/output/decrypt_one_image.cpp
  src/output/decrypt_parts.cpp
  src/output/decrypt_plan.cpp
  src/output/decrypt_streamed.cpp
  src/output/image_io.cpp
  src/output/interrupt.cpp
  src/output/merge.cpp
  src/output/protected_outputs.cpp
  src/output/rank_rewrite.cpp
  src/output/repack.cpp
  src/output/rewrite.cpp
  src/output/writer.cpp
)
add_library(cryptomatte::core ALIAS cryptomatte_core)
# A unity build: most of core's files compile as one translation unit, so OpenEXR's, fmt's and
# nlohmann-json's headers are parsed once, not 35 times (about a third of the CPU time). The hot
# loops (decoding, summing, diffing) keep translation units of their own, so the optimiser sees
# them as before and they build beside the rest on another core.
set_target_properties(cryptomatte_core PROPERTIES UNITY_BUILD ${CRYPTOMATTE_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 0)
set_source_files_properties(src/exr/chunk_decoder.cpp src/exr/chunk_writer.cpp src/exr/compression.cpp src/coverage_stats.cpp src/diff.cpp src/labels.cpp src/matte.cpp src/exr/rank_reader.cpp
  src/pick.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(cryptomatte_core PROPERTIES
  EXPORT_NAME core
  OUTPUT_NAME cryptomatte
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(cryptomatte_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Internal headers are included from core/src: "exr/chunk_decoder.h", "output/atomic_write.h".
target_include_directories(cryptomatte_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(cryptomatte_core PUBLIC cxx_std_20)
cryptomatte_fuzz_coverage(cryptomatte_core)
target_compile_options(cryptomatte_core PRIVATE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)
target_link_libraries(cryptomatte_core
  PRIVATE OpenEXR::OpenEXR OpenEXR::OpenEXRCore PkgConfig::LIBDEFLATE PkgConfig::OCIO ZLIB::ZLIB Imath::Imath nlohmann_json::nlohmann_json fmt::fmt Threads::Threads
          ${CMAKE_DL_LIBS})

# Non-EXR outputs go through OpenImageIO in a plugin that core loads on demand: linking
# OpenImageIO directly would cost every process some 0.4 s of library loading.
add_library(cryptomatte_oiio MODULE src/output/oiio_plugin.cpp)
set_target_properties(cryptomatte_oiio PROPERTIES
  PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cryptomatte
  CXX_VISIBILITY_PRESET hidden)
target_link_libraries(cryptomatte_oiio PRIVATE PkgConfig::OIIO)
target_include_directories(cryptomatte_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
add_dependencies(cryptomatte_core cryptomatte_oiio)
# Relocatable: the build and the install put the plugin at <libdir>/cryptomatte under their top
# folder, and core looks for it relative to the program holding it (or where the installed
# package says), never at a path of this machine (image_io.cpp, plugin_folders).
set(CRYPTOMATTE_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cryptomatte)
set_source_files_properties(src/output/image_io.cpp PROPERTIES COMPILE_DEFINITIONS
  "CRYPTOMATTE_PLUGIN_FILE=\"cryptomatte_oiio.so\";CRYPTOMATTE_PLUGIN_SUBDIR=\"${CRYPTOMATTE_PLUGIN_INSTALL_DIR}\"")
install(TARGETS cryptomatte_oiio LIBRARY DESTINATION ${CRYPTOMATTE_PLUGIN_INSTALL_DIR})

# The OpenColorIO config hosts show and write frames through when $OCIO is not set
# (display_transform.h): found beside the program, else in the source tree.
set(CRYPTOMATTE_SOURCE_OCIO ${CMAKE_CURRENT_SOURCE_DIR}/ocio/config.ocio CACHE INTERNAL "")
set_source_files_properties(src/display_transform.cpp PROPERTIES COMPILE_DEFINITIONS
  "CRYPTOMATTE_SOURCE_OCIO=\"${CRYPTOMATTE_SOURCE_OCIO}\"")
install(FILES ocio/config.ocio DESTINATION ${CMAKE_INSTALL_DATADIR}/cryptomatte/ocio)

install(TARGETS cryptomatte_core EXPORT cryptomatteTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/cryptomatte DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

include(CMakePackageConfigHelpers)
set(_cfgdir ${CMAKE_INSTALL_LIBDIR}/cmake/cryptomatte)
install(EXPORT cryptomatteTargets NAMESPACE cryptomatte:: DESTINATION ${_cfgdir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cryptomatteConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cryptomatteConfig.cmake INSTALL_DESTINATION ${_cfgdir}
  PATH_VARS CRYPTOMATTE_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cryptomatteConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cryptomatteConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cryptomatteConfigVersion.cmake
        DESTINATION ${_cfgdir})
