# `cmake --install` into a temporary prefix, then the installed skillab from there: its plugins, a
# short run on the grid world and the Python import, with nothing of skillab in the default prefix.
# Serial: it looks at the default prefix, which an install without --prefix writes. The import uses the
# Python the module was built for (Python3_EXECUTABLE, cached by python/CMakeLists.txt).
add_test(NAME install_prefix
  COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
          -DDEFAULT_PREFIX=${CMAKE_INSTALL_PREFIX} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
          -DPYTHON=${Python3_EXECUTABLE} -DPYTHON_INSTALL_DIR=${SKILLAB_PYTHON_INSTALL_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_prefix_test.cmake)
set_tests_properties(install_prefix PROPERTIES TIMEOUT 600 LABELS "command;integration" RUN_SERIAL TRUE)
