# The Python module `cryptomatte`: pybind11 bindings over cryptomatte::core, with numpy.
# Built as build/python/cryptomatte.<abi>.so; use it with PYTHONPATH=build/python.
pybind11_add_module(cryptomatte_python MODULE
  module.cpp
  common.cpp
  bind_ids.cpp
  bind_selection.cpp
  bind_file.cpp
  bind_frame.cpp
  bind_nodes.cpp
  bind_diff.cpp
  bind_rewrite.cpp
  bind_dataset.cpp
)
set_target_properties(cryptomatte_python PROPERTIES
  OUTPUT_NAME cryptomatte
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(cryptomatte_python PRIVATE -Wall -Wextra
  $<$<BOOL:${CRYPTOMATTE_WARNINGS_AS_ERRORS}>:-Werror>)
target_compile_definitions(cryptomatte_python PRIVATE CRYPTOMATTE_VERSION="${PROJECT_VERSION}")
target_link_libraries(cryptomatte_python PRIVATE cryptomatte::core fmt::fmt)

# Installed into <prefix>/lib/pythonX.Y/dist-packages (on Debian's sys.path for /usr/local).
set(CRYPTOMATTE_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where to install the Python module, relative to the prefix")
install(TARGETS cryptomatte_python LIBRARY DESTINATION ${CRYPTOMATTE_PYTHON_INSTALL_DIR} COMPONENT python)

if(CRYPTOMATTE_BUILD_TESTS)
  add_test(NAME python_module
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(_python_test_env
    "PYTHONPATH=$<TARGET_FILE_DIR:cryptomatte_python>"
    "CRYPTOMATTE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "PYTHONDONTWRITEBYTECODE=1")
  if(TARGET cryptomatte_cli)
    # Errors must read as the CLI's; the tests compare when the command is built.
    list(APPEND _python_test_env "CRYPTOMATTE_CLI=$<TARGET_FILE:cryptomatte_cli>")
  endif()
  set_tests_properties(python_module PROPERTIES ENVIRONMENT "${_python_test_env}" TIMEOUT 600)
endif()
