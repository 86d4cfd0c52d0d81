# Installs skillab into a temporary prefix and imports the installed Python package from there (not
# from the build tree): one documented PYTHONPATH line, then a World on the installed configs and an
# encoder plugin.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(PREFIX ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${PREFIX}
  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed (${rc}): ${err}")
endif()
set(SITE ${PREFIX}/${PYTHON_INSTALL_DIR})
set(CODE "
import skillab
assert skillab.__file__.startswith('${SITE}'), skillab.__file__
w = skillab.World('${PREFIX}/share/skillab/configs/experiment/topple.yaml',
                  ['simulator=grid', 'renderer=sketch', 'roadmap=grid_trm'])
assert w.reset(seed=0).shape == (2, 75, 100)
assert skillab.encoder('incsfa').output_dim == 1
print('installed skillab', skillab.__version__, 'from', skillab.__file__)
")
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=SKILLAB_PLUGIN_PATH PYTHONPATH=${SITE}
    ${PYTHON} -c "${CODE}"
  WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "importing the installed package failed (${rc}):\n${out}\n${err}")
endif()
message(STATUS "${out}")
