find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Where the official Psyop samples live; tests that need them skip when absent.
set(CRYPTOMATTE_CONFORMANCE_DIR "${PROJECT_SOURCE_DIR}/../shared/conformance/psyop"
    CACHE PATH "Folder with the official Psyop Cryptomatte sample images")

# One executable per concept, so a failing area is obvious from the test name.
function(cryptomatte_unit_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE cryptomatte::core GTest::gtest_main fmt::fmt
                        nlohmann_json::nlohmann_json OpenEXR::OpenEXR Imath::Imath PkgConfig::OIIO)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    CRYPTOMATTE_CONFORMANCE_DIR="${CRYPTOMATTE_CONFORMANCE_DIR}"
    CRYPTOMATTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CRYPTOMATTE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

foreach(t IN ITEMS test_id test_manifest test_matte_list)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    cryptomatte_unit_test(${t})
  endif()
endforeach()
