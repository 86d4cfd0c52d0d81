# Encoder chains: built by Components from a config section, trained, saved and loaded whole, with
# the real `histogram` and `incsfa` plugins (found in build/lib/skillab/plugins next to build/bin).
skillab_add_test(encoder_chain_test SOURCES chain_test.cpp)
if(TARGET encoder_chain_test)
  target_compile_definitions(encoder_chain_test PRIVATE SKILLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  foreach(_dep skillab_encoder_histogram skillab_encoder_incsfa skillab_encoder_batch_sfa
      skillab_encoder_ccipca skillab_encoder_quadratic)
    if(TARGET ${_dep})
      add_dependencies(encoder_chain_test ${_dep})
    endif()
  endforeach()
endif()

# `skillab run` / `validate` with a chain on the grid world (seconds), and `apply --stages`, as subprocesses.
skillab_add_test(encoder_chain_run_test SOURCES run_test.cpp LABELS command integration)
if(TARGET encoder_chain_run_test)
  target_compile_definitions(encoder_chain_run_test PRIVATE SKILLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  foreach(_dep skillab skillab_encoder_histogram skillab_encoder_incsfa skillab_encoder_kurtosis_select
      skillab_simulator_grid skillab_renderer_sketch skillab_roadmap_grid_trm skillab_clusterer_roc
      skillab_learner_lspi)
    if(TARGET ${_dep})
      add_dependencies(encoder_chain_run_test ${_dep})
    endif()
  endforeach()
endif()
