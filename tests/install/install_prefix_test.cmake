# Installs skillab into a temporary prefix P and uses it from there: the plugins must land in
# P/lib/skillab/plugins (not in the default prefix's), and P/bin/skillab must list them, run the grid
# world and (when the Python module is installed) import from P, all with nothing of skillab in the
# default prefix to fall back on.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(PREFIX ${WORK_DIR}/prefix)

# What skillab installs, under `prefix`.
function(skillab_files_in prefix out)
  file(GLOB found LIST_DIRECTORIES true
       ${prefix}/bin/skillab ${prefix}/${LIBDIR}/libskillab* ${prefix}/${LIBDIR}/skillab
       ${prefix}/${LIBDIR}/cmake/skillab ${prefix}/include/skillab ${prefix}/share/skillab
       ${prefix}/lib/python3*/dist-packages/skillab)
  set(${out} "${found}" PARENT_SCOPE)
endfunction()

function(run_step what)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=SKILLAB_PLUGIN_PATH
                  --unset=SKILLAB_CONFIG_PATH --unset=LD_LIBRARY_PATH --unset=PYTHONPATH ${ARGN}
                  WORKING_DIRECTORY ${WORK_DIR}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(STEP_OUTPUT "${out}${err}" PARENT_SCOPE)
endfunction()

skillab_files_in(${DEFAULT_PREFIX} before)
if(before)
  string(REPLACE ";" "\n  " list "${before}")
  message(FATAL_ERROR "the default prefix ${DEFAULT_PREFIX} already holds skillab files:\n  ${list}\n"
          "This test installs into a temporary prefix and must show that skillab works from there "
          "alone; remove these (left by a `cmake --install build` without --prefix) and run it again.")
endif()

execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${PREFIX}
  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BINARY_DIR} --prefix ${PREFIX} failed (${rc}): ${err}")
endif()
skillab_files_in(${DEFAULT_PREFIX} leaked)
if(leaked)
  # Only this install can have put them there (the prefix was clean): take them out again.
  file(STRINGS ${BINARY_DIR}/install_manifest.txt manifest)
  foreach(f ${manifest})
    string(FIND "${f}" "${DEFAULT_PREFIX}/" at)
    if(at EQUAL 0)
      file(REMOVE ${f})
    endif()
  endforeach()
  foreach(d ${leaked})
    if(IS_DIRECTORY ${d})
      file(GLOB_RECURSE left ${d}/*)
      if(NOT left)
        file(REMOVE_RECURSE ${d})
      endif()
    endif()
  endforeach()
  string(REPLACE ";" "\n  " list "${leaked}")
  message(FATAL_ERROR "cmake --install --prefix ${PREFIX} wrote into the default prefix "
          "${DEFAULT_PREFIX}:\n  ${list}\n(an absolute install DESTINATION; removed again)")
endif()
set(PLUGINS ${PREFIX}/${LIBDIR}/skillab/plugins)
foreach(p simulator_grid renderer_sketch roadmap_grid_trm encoder_incsfa clusterer_roc learner_lspi)
  if(NOT EXISTS ${PLUGINS}/skillab_${p}.so)
    message(FATAL_ERROR "the install did not put skillab_${p}.so into ${PLUGINS}")
  endif()
endforeach()

# `skillab plugins` from the prefix lists the prefix's plugins.
run_step("${PREFIX}/bin/skillab plugins" ${PREFIX}/bin/skillab plugins)
string(FIND "${STEP_OUTPUT}" "${PLUGINS}/skillab_simulator_grid.so" found)
if(found EQUAL -1)
  message(FATAL_ERROR "skillab plugins did not list ${PLUGINS}/skillab_simulator_grid.so:\n${STEP_OUTPUT}")
endif()

# A short real run: Experiment 1 on the grid world, with the prefix's configs.
run_step("skillab run from ${PREFIX}" ${CMAKE_COMMAND} -E chdir ${PREFIX}/share/skillab
         ${CMAKE_COMMAND} -E env SKILLAB_CACHE_DIR=${WORK_DIR}/cache
         ${PREFIX}/bin/skillab run configs/experiment/topple.yaml simulator=grid renderer=sketch
         roadmap=grid_trm output.figures=false --no-progress --out ${WORK_DIR}/run)
if(NOT EXISTS ${WORK_DIR}/run/summary.json OR EXISTS ${WORK_DIR}/run/INCOMPLETE)
  message(FATAL_ERROR "the run from ${PREFIX} did not finish:\n${STEP_OUTPUT}")
endif()

# The Python module, when it is installed: imported from the prefix, it finds the prefix's plugins.
set(SITE ${PREFIX}/${PYTHON_INSTALL_DIR})
if(PYTHON AND PYTHON_INSTALL_DIR AND EXISTS ${SITE}/skillab)
  set(CODE "
import os, skillab
assert skillab.__file__.startswith('${SITE}/'), skillab.__file__
hits = [d for d in skillab.plugin_search_paths()
        if os.path.isfile(os.path.join(d, 'skillab_simulator_grid.so'))]
assert hits and os.path.realpath(hits[0]) == os.path.realpath('${PLUGINS}'), hits
assert skillab.encoder('incsfa').output_dim == 1
print('imported', skillab.__file__, 'plugins from', hits[0])
")
  run_step("importing skillab from ${SITE}" ${CMAKE_COMMAND} -E env PYTHONPATH=${SITE}
           ${PYTHON} -c "${CODE}")
  message(STATUS "${STEP_OUTPUT}")
else()
  message(STATUS "the Python module is not installed in ${SITE}: import not checked")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
message(STATUS "installed into ${PREFIX}: plugins listed, a grid run and the import work from there")
