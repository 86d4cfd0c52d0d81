# End-to-end tests of `skillab run` on the grid world (run as a subprocess, found next to the test
# executable): --overwrite, the INCOMPLETE marker, run.log flushed as the run goes, SIGINT / SIGTERM, the
# run directory's lock, options that can never join (unreachable_option_test.cpp), and every shipped
# experiment file validating (shipped_configs_test.cpp).
skillab_add_test(run_command_test SOURCES run_command_test.cpp unreachable_option_test.cpp resume_test.cpp
  shipped_configs_test.cpp
  LABELS command integration threads)
if(TARGET run_command_test)
  target_compile_definitions(run_command_test PRIVATE SKILLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  foreach(_dep skillab skillab_simulator_grid skillab_renderer_sketch skillab_roadmap_grid_trm
          skillab_simulator_bullet skillab_renderer_osmesa skillab_roadmap_nes_trm
          skillab_encoder_incsfa skillab_clusterer_roc skillab_learner_lspi)
    if(TARGET ${_dep})
      add_dependencies(run_command_test ${_dep})
    endif()
  endforeach()
endif()
