# Installs the kernel component of skillab alone into a temporary prefix, builds
# examples/out_of_tree_plugin against it with find_package(skillab COMPONENTS kernel), runs the encoder
# conformance suite installed with the kernel on it, then checks that a whole install of skillab loads
# the plugin via SKILLAB_PLUGIN_PATH.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(KERNEL_PREFIX ${WORK_DIR}/kernel-prefix)
set(PREFIX ${WORK_DIR}/prefix)

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(STEP_OUTPUT "${out}${err}" PARENT_SCOPE)
endfunction()

# The kernel component: the kernel's library, headers, package files and conformance suites, and
# nothing of the pipeline, the sweep or the program.
run_step("install --component kernel" ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${KERNEL_PREFIX}
         --component kernel)
foreach(f include/skillab/config.hpp include/skillab/plugin.hpp share/skillab/conformance/conformance.hpp
          share/skillab/conformance/encoder_conformance.cpp share/skillab/conformance/support.cpp)
  if(NOT EXISTS ${KERNEL_PREFIX}/${f})
    message(FATAL_ERROR "the kernel component did not install ${f}")
  endif()
endforeach()
file(GLOB_RECURSE kernel_files RELATIVE ${KERNEL_PREFIX} ${KERNEL_PREFIX}/*)
foreach(f ${kernel_files})
  if(f MATCHES "^bin/|skillab_pipeline|skillab_sweep|include/skillab/(pipeline|sweep)/|/plugins/|configs/")
    message(FATAL_ERROR "the kernel component installed ${f}, which belongs to another component")
  endif()
endforeach()
# A sanitizer build's kernel is instrumented: the example is built with the same runtime
# (SANITIZE_FLAGS, empty otherwise), as a user's plugin for that build would be.
set(example_flags)
if(SANITIZE_FLAGS)
  foreach(v CMAKE_CXX_FLAGS CMAKE_EXE_LINKER_FLAGS CMAKE_SHARED_LINKER_FLAGS CMAKE_MODULE_LINKER_FLAGS)
    list(APPEND example_flags "-D${v}=${SANITIZE_FLAGS}")
  endforeach()
endif()
run_step("configure example" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/out_of_tree_plugin
         -B ${WORK_DIR}/example -DCMAKE_PREFIX_PATH=${KERNEL_PREFIX} -DCMAKE_BUILD_TYPE=Release
         ${example_flags})
run_step("build example" ${CMAKE_COMMAND} --build ${WORK_DIR}/example)
if(NOT EXISTS ${WORK_DIR}/example/skillab_encoder_frame_mean.so)
  message(FATAL_ERROR "the example did not produce skillab_encoder_frame_mean.so")
endif()
# The plugin links the kernel only.
find_program(READELF readelf)
if(READELF)
  run_step("readelf" ${READELF} -d ${WORK_DIR}/example/skillab_encoder_frame_mean.so)
  if(NOT STEP_OUTPUT MATCHES "NEEDED[^\n]*libskillab\\.so" OR STEP_OUTPUT MATCHES "libskillab_")
    message(FATAL_ERROR "the example should need libskillab and no other skillab library:\n${STEP_OUTPUT}")
  endif()
endif()
# The installed conformance suite on the plugin: the same contract as the plugins in the skillab tree.
run_step("conformance suite" ${CMAKE_COMMAND} -E env --unset=SKILLAB_PLUGIN_PATH
         ${CTEST} --test-dir ${WORK_DIR}/example --output-on-failure)
if(NOT STEP_OUTPUT MATCHES "100% tests passed" OR NOT STEP_OUTPUT MATCHES "EncoderConformance")
  message(FATAL_ERROR "the example's conformance suite did not run:\n${STEP_OUTPUT}")
endif()

# The whole package: the installed program loads the plugin.
run_step("install" ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${PREFIX})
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
message(STATUS "out-of-tree plugin built against the kernel component, passed its conformance suite, loaded")
