# Simulator `grid`: the fast kinematic world (a hand on the pose grid, a cup, an interactor; no physics).
skillab_add_plugin(skillab_simulator_grid KIND simulator NAME grid SOURCES src/grid.cpp)

skillab_add_test(grid_test SOURCES test/grid_test.cpp)
if(TARGET grid_test)
  add_dependencies(grid_test skillab_simulator_grid skillab_roadmap_grid_trm)
endif()
skillab_add_conformance_test(skillab_simulator_grid KIND simulator NAME grid SEEDED ROADMAP grid_trm RENDERER sketch)
