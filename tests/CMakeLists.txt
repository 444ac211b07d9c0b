find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Test code is compiled at -O1 in Release builds: what it calls (core, the CLI) keeps -O3, and
# -O1 compiles gtest-heavy files in about 70% of the time (test_writer.cpp: 11.5 s to 8.4 s).
function(cryptomatte_test_optimisation target)
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1>)
endfunction()

# One executable per concept, so a failing area is obvious from the test name.
#   cryptomatte_unit_test(NAME [SOURCES...] [COST N])
# COST: ctest starts costlier tests first. A fresh clone has no timings of earlier runs, so the
# slow tests (the corrupt corpus) are marked, or they start last and run alone on one core.
function(cryptomatte_unit_test name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "COST" "")
  add_executable(${name} ${name}.cpp ${ARG_UNPARSED_ARGUMENTS})
  cryptomatte_test_optimisation(${name})
  target_link_libraries(${name} PRIVATE cryptomatte::core GTest::gtest_main fmt::fmt
                        nlohmann_json::nlohmann_json OpenEXR::OpenEXR Imath::Imath PkgConfig::OIIO)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    CRYPTOMATTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CRYPTOMATTE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  if(ARG_COST)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES COST ${ARG_COST})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

foreach(t IN ITEMS test_id test_manifest test_matte_list test_colour_layers)
  cryptomatte_unit_test(${t})
endforeach()
# White-box for the metadata keys writers use (core/src/metadata.h).
target_include_directories(test_id PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

add_library(cryptomatte_test_support STATIC support/synthetic_exr.cpp support/run_command.cpp)
cryptomatte_test_optimisation(cryptomatte_test_support)
target_link_libraries(cryptomatte_test_support PUBLIC cryptomatte::core OpenEXR::OpenEXR Imath::Imath fmt::fmt)
target_include_directories(cryptomatte_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_manifest PRIVATE cryptomatte_test_support)

# A unit test that also runs the `cryptomatte` program (CRYPTOMATTE_CLI is its path).
function(cryptomatte_cli_test name)
  cryptomatte_unit_test(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cryptomatte_test_support)
  target_compile_definitions(${name} PRIVATE CRYPTOMATTE_CLI="$<TARGET_FILE:cryptomatte_cli>")
  add_dependencies(${name} cryptomatte_cli)
endfunction()

cryptomatte_unit_test(test_file)
# White-box for rank-channel discovery (core/src/layers.h).
target_include_directories(test_file PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
cryptomatte_unit_test(test_conformance)
target_link_libraries(test_file PRIVATE cryptomatte_test_support)
# White-box: the fast decoder is internal, so this test sees core/src.
cryptomatte_unit_test(test_chunk_decoder)
target_link_libraries(test_chunk_decoder PRIVATE cryptomatte_test_support)
target_include_directories(test_chunk_decoder PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
cryptomatte_unit_test(test_chunk_writer)
target_link_libraries(test_chunk_writer PRIVATE cryptomatte_test_support)
target_include_directories(test_chunk_writer PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

if(TARGET cryptomatte_cli)
  cryptomatte_cli_test(test_cli test_cli_no_silent.cpp)
  cryptomatte_cli_test(test_image_diff)
  cryptomatte_cli_test(test_rewrite)
  cryptomatte_cli_test(test_repack)
  cryptomatte_cli_test(test_cli_dataset)
  if(TARGET cryptomatte_render)  # renders of the bundled scenes and an analytic one
    target_compile_definitions(test_cli_dataset PRIVATE CRYPTOMATTE_RENDER="$<TARGET_FILE:cryptomatte_render>")
    add_dependencies(test_cli_dataset cryptomatte_render)
  endif()
  if(TARGET cryptomatte_render)  # the bundled scenes rendered whole and split, then merged
    cryptomatte_cli_test(test_merge)
    target_compile_definitions(test_merge PRIVATE CRYPTOMATTE_RENDER="$<TARGET_FILE:cryptomatte_render>")
    add_dependencies(test_merge cryptomatte_render)
  endif()
  # Which fast path ran, for every class of real input (white-box: it reports into a log).
  cryptomatte_cli_test(test_accelerators)
  target_include_directories(test_accelerators PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
endif()

# The installed package works for a separate project (find_package(cryptomatte CONFIG)).
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}"
    -DSAMPLE=${PROJECT_SOURCE_DIR}/samples/psyop/cornellBox_CryptoWildcard.0001.exr
    -DSCENE=${PROJECT_SOURCE_DIR}/samples/scenes/dof.json
    "-DEXPECTED=uCryptoWildcard 111733.5225\npng 111733.5"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600 COST 50)
if(CRYPTOMATTE_SANITIZE)
  # clang 14's LeakSanitizer scans the dynamic TLS of the libraries OpenImageIO's plugin loads at
  # the exit-time leak check, and on Debian 12's glibc one entry is garbage ("DTLS 5 at
  # 0x1d3f-0x2c00002e41"): its tracer dies with signal 11, in some builds every time, whatever
  # the program did. Leak checking is off for the consumer alone; AddressSanitizer's and UBSan's
  # checks stay, and every other test (the CLI writing PNGs included) keeps leak checking.
  set_tests_properties(consumer_find_package PROPERTIES
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# Sequences and batches: patterns, frame ranges, discovery, outputs; the batch runner.
cryptomatte_unit_test(test_sequence)
target_link_libraries(test_sequence PRIVATE cryptomatte_test_support)
if(TARGET cryptomatte_cli_support)
  cryptomatte_unit_test(test_batch)
  target_link_libraries(test_batch PRIVATE cryptomatte_cli_support cryptomatte_test_support)
endif()

cryptomatte_unit_test(test_nodes)
target_link_libraries(test_nodes PRIVATE cryptomatte_test_support)
# Label maps: each pixel's dominant ID (labels.h).
cryptomatte_unit_test(test_labels)
target_link_libraries(test_labels PRIVATE cryptomatte_test_support)
# COCO's run-length encoding of masks (coco_rle.h).
cryptomatte_unit_test(test_coco_rle)
target_link_libraries(test_coco_rle PRIVATE cryptomatte_test_support)
# Dataset annotations: categories and each frame's instances (dataset.h).
cryptomatte_unit_test(test_dataset)
target_link_libraries(test_dataset PRIVATE cryptomatte_test_support)
cryptomatte_unit_test(test_coverage_stats)
target_link_libraries(test_coverage_stats PRIVATE cryptomatte_test_support)
cryptomatte_unit_test(test_manifest_tree)
target_link_libraries(test_manifest_tree PRIVATE cryptomatte_test_support)
# Extraction straight from a file to images (extract.h), and errors that name their file and type.
cryptomatte_unit_test(test_extract)
target_link_libraries(test_extract PRIVATE cryptomatte_test_support)
# White-box for what the routes of write_decrypt share (core/src/nodes, core/src/output).
target_include_directories(test_extract PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
# Picking and matte lists exactly as the Nuke gizmo does them.
cryptomatte_unit_test(test_picking)
target_link_libraries(test_picking PRIVATE cryptomatte_test_support)
# The execution model: the shared pool, and concurrent callers.
cryptomatte_unit_test(test_parallel)

# The Cryptomatte writer, read back through the decoder.
cryptomatte_unit_test(test_writer)
target_link_libraries(test_writer PRIVATE cryptomatte_test_support)
# White-box for one helper: messages never name the temporary file (core/src/atomic_write.h).
target_include_directories(test_writer PRIVATE ${PROJECT_SOURCE_DIR}/core/src)


# The semantic diff (diff.h) and `cryptomatte diff`.
if(TARGET cryptomatte_cli)
  cryptomatte_cli_test(test_diff)
  cryptomatte_cli_test(test_cli_pipeline)
endif()

# Hostile input (docs/robustness.md): the corrupt-file corpus generator (scripts/corrupt-corpus),
# and the command run over every case of it.
add_executable(corrupt_corpus corrupt_corpus.cpp)
target_link_libraries(corrupt_corpus PRIVATE cryptomatte_test_support fmt::fmt)
if(TARGET cryptomatte_cli)
  cryptomatte_cli_test(test_corrupt_corpus COST 100)
  target_compile_definitions(test_corrupt_corpus PRIVATE CRYPTOMATTE_CORRUPT_CORPUS="$<TARGET_FILE:corrupt_corpus>")
  add_dependencies(test_corrupt_corpus corrupt_corpus)
  if(TARGET cryptomatte_renderer)  # regressions of the scene fuzzer
    target_link_libraries(test_corrupt_corpus PRIVATE cryptomatte_renderer)
    target_compile_definitions(test_corrupt_corpus PRIVATE CRYPTOMATTE_HAVE_RENDERER=1)
  endif()
endif()

# Every README line runs as written: its commands on the bundled samples, in a scratch folder.
if(TARGET cryptomatte_cli AND TARGET cryptomatte_render AND EXISTS /usr/bin/python3)
  add_test(NAME readme_commands
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(readme_commands PROPERTIES TIMEOUT 300)
endif()

# What the unity build could hide (tests/unity_check.cmake): every core file compiles alone, and
# all of core as one unit.
get_target_property(_core_sources cryptomatte_core SOURCES)
set(_core_files)
foreach(_source IN LISTS _core_sources)
  list(APPEND _core_files "${PROJECT_SOURCE_DIR}/core/${_source}")
endforeach()
set(_core_includes "${PROJECT_SOURCE_DIR}/core/include" "${PROJECT_SOURCE_DIR}/core/src")
foreach(_dependency OpenEXR::OpenEXRConfig Imath::ImathConfig OpenEXR::OpenEXR)
  get_target_property(_dirs ${_dependency} INTERFACE_INCLUDE_DIRECTORIES)
  list(APPEND _core_includes ${_dirs})
endforeach()
list(APPEND _core_includes ${LIBDEFLATE_INCLUDE_DIRS})
foreach(_mode one-unit alone)
  set(_name core_compiles_as_one_unit)
  if(_mode STREQUAL "alone")
    set(_name core_files_compile_alone)
  endif()
  add_test(NAME ${_name}
    COMMAND ${CMAKE_COMMAND} -DMODE=${_mode} -DCOMPILER=${CMAKE_CXX_COMPILER} "-DSOURCES=${_core_files}"
      "-DINCLUDES=${_core_includes}" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/core_as_one_unit.cpp
      -P ${CMAKE_CURRENT_SOURCE_DIR}/unity_check.cmake)
  set_tests_properties(${_name} PROPERTIES TIMEOUT 600 COST 60)
endforeach()
