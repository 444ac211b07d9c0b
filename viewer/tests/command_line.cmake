# The viewer's command line as a shell sees it: --help and usage errors without any display
# (the xcb platform and no DISPLAY, which aborts any QApplication), and --screenshot's exit
# codes. Run by ctest as viewer_command_line:
#   cmake -DVIEWER=... -DSAMPLE=... -DNOT_EXR=... -DWORK=... -P command_line.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(failures 0)

# run(NAME CODE TEXT PLATFORM ARGS...): exit code CODE, and TEXT in stdout or stderr.
function(run name code text platform)
  execute_process(
    COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY QT_QPA_PLATFORM=${platform}
            "XDG_RUNTIME_DIR=${WORK}" OCIO= "${VIEWER}" ${ARGN}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
  string(FIND "${out}${err}" "${text}" at)
  if(NOT rc STREQUAL "${code}" OR at EQUAL -1)
    message(SEND_ERROR "${name}: expected exit ${code} and '${text}', got exit ${rc}\nstdout: ${out}\nstderr: ${err}")
  else()
    message(STATUS "${name}: ok")
  endif()
endfunction()

run(help 0 "--screenshot <png>" xcb --help)
run(version 0 "cryptomatte-viewer " xcb --version)
run(bad_mode 2 "cryptomatte-viewer: error: --mode: unknown mode 'edge' (beauty, colors, edges, matte, highlight, outline)" xcb "${SAMPLE}" --mode edge)
run(bad_size 2 "cryptomatte-viewer: error: --size: '12' is not WIDTHxHEIGHT" xcb "${SAMPLE}" --size 12)
run(bad_exposure 2 "--exposure: 'bright' is not a number" xcb "${SAMPLE}" --exposure bright)
run(bad_hover 2 "--hover: '600' is not X,Y" xcb "${SAMPLE}" --hover 600)
run(jpeg_screenshot 2 "--screenshot: ${WORK}/x.jpg: the screenshot is a PNG" xcb "${SAMPLE}" --screenshot "${WORK}/x.jpg")
run(unknown_option 2 "cryptomatte-viewer: error: Unknown option 'frobnicate'" xcb --frobnicate)
run(two_files 2 "one file or sequence at a time, not 2" xcb "${SAMPLE}" "${SAMPLE}")

# A file that does not load: exit 1, its error on stderr, no screenshot.
run(not_exr 1 "${NOT_EXR}: " offscreen "${NOT_EXR}" --no-settings --screenshot "${WORK}/broken.png")
if(EXISTS "${WORK}/broken.png")
  message(SEND_ERROR "not_exr: a screenshot was written for a file that did not load")
endif()
# A sequence whose folder is missing fails before any load starts: still exit 1, not a hang.
run(missing_folder 1 "cryptomatte-viewer: error: ${WORK}/nowhere/shot.####.exr: cannot list the folder ${WORK}/nowhere: No such file or directory" offscreen "${WORK}/nowhere/shot.####.exr" --no-settings --screenshot "${WORK}/nowhere.png")
# A --layer the file does not have: a usage error that lists the types there are.
run(bad_layer 2 "cryptomatte-viewer: error: --layer: " offscreen "${SAMPLE}" --layer crypto_typo --screenshot "${WORK}/typo.png")
run(good 0 "" offscreen "${SAMPLE}" --screenshot "${WORK}/good.png" --size 800x500)
if(NOT EXISTS "${WORK}/good.png")
  message(SEND_ERROR "good: no screenshot written")
endif()
