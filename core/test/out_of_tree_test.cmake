# Installs skillab into a temporary prefix, builds examples/out_of_tree_plugin against it with
# find_package(skillab), and checks that the installed skillab loads the result via SKILLAB_PLUGIN_PATH.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(PREFIX ${WORK_DIR}/prefix)

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(STEP_OUTPUT "${out}${err}" PARENT_SCOPE)
endfunction()

run_step("install" ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${PREFIX})
run_step("configure example" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/out_of_tree_plugin
         -B ${WORK_DIR}/example -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Release)
run_step("build example" ${CMAKE_COMMAND} --build ${WORK_DIR}/example)
if(NOT EXISTS ${WORK_DIR}/example/skillab_encoder_frame_mean.so)
  message(FATAL_ERROR "the example did not produce skillab_encoder_frame_mean.so")
endif()
run_step("skillab plugins" ${CMAKE_COMMAND} -E env SKILLAB_PLUGIN_PATH=${WORK_DIR}/example
         ${PREFIX}/bin/skillab plugins)
string(FIND "${STEP_OUTPUT}" "frame_mean" found)
if(found EQUAL -1)
  message(FATAL_ERROR "skillab plugins did not list frame_mean:\n${STEP_OUTPUT}")
endif()
run_step("skillab validate" ${CMAKE_COMMAND} -E env SKILLAB_PLUGIN_PATH=${WORK_DIR}/example
         ${PREFIX}/bin/skillab validate ${SOURCE_DIR}/examples/out_of_tree_plugin/example.yaml)
# The plugin validates its own section: a misspelled key is rejected with its location (exit 2).
execute_process(COMMAND ${CMAKE_COMMAND} -E env SKILLAB_PLUGIN_PATH=${WORK_DIR}/example
                ${PREFIX}/bin/skillab validate ${SOURCE_DIR}/examples/out_of_tree_plugin/example.yaml
                encoder.min_std=-1
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "a bad value should exit 2, got ${rc}:\n${out}${err}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
message(STATUS "out-of-tree plugin built against the installed package and loaded")
