# Roadmap `grid_trm`: the trivial roadmap of a chain with no joints (one node per cell, at its target).
skillab_add_plugin(skillab_roadmap_grid_trm KIND roadmap NAME grid_trm SOURCES src/grid_trm.cpp)

skillab_add_test(grid_trm_test SOURCES test/grid_trm_test.cpp)
if(TARGET grid_trm_test)
  add_dependencies(grid_trm_test skillab_roadmap_grid_trm skillab_simulator_grid)
endif()
skillab_add_conformance_test(skillab_roadmap_grid_trm KIND roadmap NAME grid_trm SIMULATOR grid)
