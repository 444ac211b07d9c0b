# ctest driver: install the built toolkit into a scratch prefix, build the consumer
# against it with find_package(cryptomatte CONFIG), run it and check its answer.
foreach(var BUILD_DIR BUILD_TYPE SOURCE_DIR WORK_DIR CXX_COMPILER SAMPLE SCENE EXPECTED)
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

# Every installed command by its bare name, found on PATH in a clean environment (no
# CRYPTOMATTE_PLUGIN_DIR, another working folder): each finds the plugin beside the running
# executable, and writes PNG and TIFF.
set(clean env -i "PATH=${WORK_DIR}/prefix/bin:/usr/bin:/bin")
file(MAKE_DIRECTORY "${WORK_DIR}/path" "${WORK_DIR}/path/names")
foreach(ext png tif)
  execute_process(COMMAND ${clean} cryptomatte extract "${SAMPLE}" -s "*Rect*" -o "rect.${ext}" -q
                  WORKING_DIRECTORY "${WORK_DIR}/path" RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT EXISTS "${WORK_DIR}/path/rect.${ext}")
    message(FATAL_ERROR "cryptomatte from PATH wrote no ${ext} (${rc}): ${err}")
  endif()
endforeach()
# One PNG per name, written in parallel: the plugin is loaded before the workers start.
run(${clean} cryptomatte extract "${SAMPLE}" --all -o "${WORK_DIR}/path/names/{name}.png" -q)
file(GLOB pngs "${WORK_DIR}/path/names/*.png")
list(LENGTH pngs png_count)
if(NOT png_count EQUAL 7)
  message(FATAL_ERROR "cryptomatte --all from PATH wrote ${png_count} PNGs, expected 7")
endif()
run(${clean} cryptomatte-render "${SCENE}" -o "${WORK_DIR}/path/scene.exr" --quiet)
if(NOT EXISTS "${WORK_DIR}/path/scene.exr")
  message(FATAL_ERROR "cryptomatte-render from PATH wrote nothing")
endif()
if(EXISTS "${WORK_DIR}/prefix/bin/cryptomatte-viewer")
  run(${clean} QT_QPA_PLATFORM=offscreen cryptomatte-viewer --help)
endif()
# The Python module, installed and moved with the prefix: PNG and TIFF through its own copy of
# core (statements on lines: a ';' would split CMake's argument).
file(GLOB_RECURSE modules "${WORK_DIR}/prefix/*/cryptomatte*.so")
list(FILTER modules EXCLUDE REGEX "cryptomatte_oiio")
if(modules AND EXISTS /usr/bin/python3)
  list(GET modules 0 module)
  get_filename_component(module_dir "${module}" DIRECTORY)
  foreach(ext png tif)
    run(${clean} "PYTHONPATH=${module_dir}" /usr/bin/python3 -c
        "import cryptomatte\nf = cryptomatte.read_image('${WORK_DIR}/path/rect.${ext}')\ncryptomatte.write_frame('${WORK_DIR}/path/py.${ext}', f)")
    if(NOT EXISTS "${WORK_DIR}/path/py.${ext}")
      message(FATAL_ERROR "the installed Python module wrote no ${ext}")
    endif()
  endforeach()
endif()
