# The Python module `skillab` (pybind11): build/python/skillab/ holds the package and its extension
# `_skillab`, so `PYTHONPATH=build/python /usr/bin/python3 -c "import skillab"` works from the build
# tree. Built against Debian's Python (/usr/bin/python3, for which pybind11-dev, python3-numpy and
# python3-pytest are packaged) unless Python3_EXECUTABLE says otherwise. Skipped, with a message,
# when pybind11 or the Python headers are missing.
option(SKILLAB_BUILD_PYTHON "Build the Python module skillab (needs pybind11-dev)" ON)
if(NOT SKILLAB_BUILD_PYTHON)
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the skillab module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(STATUS "skillab: no Python 3 headers found: the Python module is not built (apt install python3-dev)")
  return()
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "skillab: pybind11 not found: the Python module is not built (apt install pybind11-dev)")
  return()
endif()
message(STATUS "skillab: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

set(SKILLAB_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python)
file(GLOB _py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (it would double the build time on two cores).
pybind11_add_module(skillab_python MODULE NO_EXTRAS ${_py_sources})
target_link_libraries(skillab_python PRIVATE skillab_core skillab_pipeline)
target_compile_definitions(skillab_python PRIVATE SKILLAB_VERSION="${PROJECT_VERSION}")
set_target_properties(skillab_python PROPERTIES
  OUTPUT_NAME _skillab
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${SKILLAB_PYTHON_BUILD_DIR}/skillab)

# The pure-Python part of the package, copied next to the extension on every build.
file(GLOB _py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/skillab/*.py)
set(_py_copies)
foreach(_f ${_py_files})
  get_filename_component(_n ${_f} NAME)
  add_custom_command(OUTPUT ${SKILLAB_PYTHON_BUILD_DIR}/skillab/${_n}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_f} ${SKILLAB_PYTHON_BUILD_DIR}/skillab/${_n}
    DEPENDS ${_f} VERBATIM)
  list(APPEND _py_copies ${SKILLAB_PYTHON_BUILD_DIR}/skillab/${_n})
endforeach()
add_custom_target(skillab_python_files ALL DEPENDS ${_py_copies})
add_dependencies(skillab_python skillab_python_files)
# Importing the module loads plugins: building it builds them.
get_property(_plugins GLOBAL PROPERTY SKILLAB_PLUGIN_TARGETS)
if(_plugins)
  add_dependencies(skillab_python ${_plugins})
endif()

# Install: <prefix>/lib/python3.X/dist-packages/skillab (on Debian's sys.path for /usr/local;
# otherwise PYTHONPATH=<prefix>/lib/python3.X/dist-packages).
set(SKILLAB_PYTHON_INSTALL_DIR
  "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where the Python package is installed, relative to the prefix")
# The core library relative to the installed extension, so `cmake --install --prefix DIR` works anywhere.
file(RELATIVE_PATH _py_to_lib /prefix/${SKILLAB_PYTHON_INSTALL_DIR}/skillab /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(skillab_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_py_to_lib}")
install(TARGETS skillab_python LIBRARY DESTINATION ${SKILLAB_PYTHON_INSTALL_DIR}/skillab COMPONENT runtime)
install(FILES ${_py_files} DESTINATION ${SKILLAB_PYTHON_INSTALL_DIR}/skillab COMPONENT runtime)

# Tests: pytest on Debian's Python against the build tree, and the notebook-style example.
if(SKILLAB_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
    RESULT_VARIABLE _pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(_pytest_missing)
    message(STATUS "skillab: pytest or numpy missing for ${Python3_EXECUTABLE}: the Python tests are not registered (apt install python3-pytest python3-numpy)")
  else()
    set(_py_env
      "PYTHONPATH=${SKILLAB_PYTHON_BUILD_DIR}"
      "SKILLAB_BIN=$<TARGET_FILE:skillab>"
      "SKILLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "MPLBACKEND=Agg"
      "PYTHONDONTWRITEBYTECODE=1")
    add_test(NAME PythonBindings
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(PythonBindings PROPERTIES ENVIRONMENT "${_py_env}" LABELS "python;command;integration;slow"
      TIMEOUT 600)
    add_test(NAME PythonExampleExperiment1Grid
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/experiment1_grid.py
        --out ${CMAKE_CURRENT_BINARY_DIR}/example_run
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(PythonExampleExperiment1Grid PROPERTIES ENVIRONMENT "${_py_env}"
      LABELS "python;command;e2e" TIMEOUT 600)
    # `cmake --install` into a temporary prefix, then import from there. Serial: the install tests
    # (this one, install_prefix) install from the same build tree, which writes install_manifest.txt.
    add_test(NAME PythonInstalledImport
      COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
        -DPYTHON=${Python3_EXECUTABLE} -DPYTHON_INSTALL_DIR=${SKILLAB_PYTHON_INSTALL_DIR}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
    set_tests_properties(PythonInstalledImport PROPERTIES LABELS "python;command;integration" TIMEOUT 300
      RUN_SERIAL TRUE)
  endif()
endif()
