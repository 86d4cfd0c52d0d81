# Sweep tests: spec expansion, results tables, the local backend end to end through the skillab
# program, and the Slurm backend on a single-node cluster the test starts itself (skipped without Slurm).
add_executable(sweep_fake_run fake_run.cpp)
target_link_libraries(sweep_fake_run PRIVATE skillab_core)

set(_sweep_defs SKILLAB_BIN="$<TARGET_FILE:skillab>" FAKE_RUN="$<TARGET_FILE:sweep_fake_run>"
    SKILLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
skillab_add_test(sweep_test SOURCES spec_test.cpp results_test.cpp local_test.cpp
                 LIBRARIES skillab_sweep_static LABELS command integration)
skillab_add_test(sweep_slurm_test SOURCES slurm_test.cpp LABELS command integration slow)
foreach(_t sweep_test sweep_slurm_test)
  if(TARGET ${_t})
    target_compile_definitions(${_t} PRIVATE ${_sweep_defs})
    add_dependencies(${_t} skillab sweep_fake_run)
  endif()
endforeach()
# The grid-world sweep test runs the real pipeline with these plugins (it is skipped without them).
foreach(_p skillab_simulator_grid skillab_renderer_sketch skillab_roadmap_grid_trm
        skillab_encoder_incsfa skillab_clusterer_roc skillab_learner_lspi)
  if(TARGET ${_p} AND TARGET sweep_test)
    add_dependencies(sweep_test ${_p})
  endif()
endforeach()
