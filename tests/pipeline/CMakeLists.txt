# The pipeline's tests: unit tests of Curious Dr. MISFA's internals with fakes, and end-to-end runs of the
# experiments on the grid world through the skillab program.
skillab_add_test(pipeline_unit_test SOURCES misfa_test.cpp curiosity_rules_test.cpp information_test.cpp LIBRARIES skillab_pipeline_static)
skillab_add_test(skill_options_test SOURCES skill_options_test.cpp LIBRARIES skillab_pipeline_static)
skillab_add_test(world_test SOURCES world_test.cpp LIBRARIES skillab_pipeline_static
                 LABELS unit threads)
skillab_add_test(checkpoint_test SOURCES checkpoint_test.cpp LIBRARIES skillab_pipeline_static)
skillab_add_test(default_groups_test SOURCES default_groups_test.cpp LIBRARIES skillab_pipeline_static)
target_compile_definitions(default_groups_test PRIVATE SKILLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
skillab_add_test(render_thread_stress_test SOURCES render_thread_stress_test.cpp
                 LIBRARIES skillab_pipeline_static LABELS unit slow threads)

if(EXISTS ${PROJECT_SOURCE_DIR}/plugins/grid/CMakeLists.txt AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e_test.cpp)
  skillab_add_test(pipeline_e2e_test SOURCES e2e_test.cpp LABELS command e2e slow)
  target_compile_definitions(pipeline_e2e_test PRIVATE SKILLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(pipeline_e2e_test skillab)
  foreach(_p skillab_simulator_grid skillab_renderer_sketch skillab_roadmap_grid_trm skillab_encoder_incsfa
             skillab_encoder_batch_sfa skillab_clusterer_roc skillab_clusterer_online_kmeans
             skillab_learner_lspi skillab_learner_value_iteration)
    if(TARGET ${_p})
      add_dependencies(pipeline_e2e_test ${_p})
    endif()
  endforeach()
  # The README's main job on the default plugins, when they are built.
  if(TARGET skillab_simulator_bullet AND TARGET skillab_renderer_osmesa AND TARGET skillab_roadmap_nes_trm)
    target_compile_definitions(pipeline_e2e_test PRIVATE SKILLAB_HAVE_BULLET_WORLD=1)
    add_dependencies(pipeline_e2e_test skillab_simulator_bullet skillab_renderer_osmesa
                     skillab_roadmap_nes_trm)
  endif()
endif()
