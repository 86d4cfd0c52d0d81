# End-to-end tests of `skillab roadmap` (run as a subprocess, found next to the test executable): the fast
# grid world, and the bullet humanoid with the nes_trm roadmap and its cache when that simulator is built.
skillab_add_test(roadmap_command_test SOURCES roadmap_command_test.cpp LABELS command integration)
if(TARGET roadmap_command_test)
  foreach(_dep skillab skillab_simulator_grid skillab_roadmap_grid_trm skillab_simulator_bullet
          skillab_roadmap_nes_trm)
    if(TARGET ${_dep})
      add_dependencies(roadmap_command_test ${_dep})
    endif()
  endforeach()
endif()
