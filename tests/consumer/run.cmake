# ctest driver: install the built toolkit into a scratch prefix, build the consumer
# against it with find_package(cryptomatte CONFIG), run it and check its answer.
foreach(var BUILD_DIR BUILD_TYPE SOURCE_DIR WORK_DIR CXX_COMPILER SAMPLE EXPECTED)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run.cmake needs -D${var}=...")
  endif()
endforeach()

file(REMOVE_RECURSE "${WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/installed")
# Relocatable: the install works from wherever it is moved, and holds no path of the build
# (checked without debug information, which names the build folder by design).
file(RENAME "${WORK_DIR}/installed" "${WORK_DIR}/prefix")
if(BUILD_TYPE STREQUAL "Release")
  file(GLOB_RECURSE installed_files "${WORK_DIR}/prefix/*")
  foreach(f ${installed_files})
    file(STRINGS "${f}" build_paths REGEX "${BUILD_DIR}")
    if(build_paths)
      message(FATAL_ERROR "${f} holds the build folder's path ${BUILD_DIR}")
    endif()
  endforeach()
endif()
# The toolkit's own compiler: a sanitized build's library needs that compiler's runtime.
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build" -j 2)
run("${WORK_DIR}/build/consumer" "${SAMPLE}" "*Rect*" "${WORK_DIR}/rect.png")
string(STRIP "${last_output}" answer)
if(NOT answer STREQUAL EXPECTED)
  message(FATAL_ERROR "consumer printed '${answer}', expected '${EXPECTED}'")
endif()
message(STATUS "consumer printed '${answer}'")
# The installed CLI, moved, finds its plugin too.
run("${WORK_DIR}/prefix/bin/cryptomatte" extract "${SAMPLE}" -s "*Rect*" -o "${WORK_DIR}/cli.png" -q)
if(NOT EXISTS "${WORK_DIR}/cli.png")
  message(FATAL_ERROR "the installed cryptomatte wrote no PNG")
endif()
