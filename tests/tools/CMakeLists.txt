# Tools: the NPY reader/writer, and the `apply` and `solve` commands end to end (the tests run
# build/bin/skillab as a subprocess, found next to their own executable).
skillab_add_test(npy_test SOURCES npy_test.cpp)
skillab_add_test(tool_commands_test SOURCES commands_test.cpp LABELS command integration)
if(TARGET tool_commands_test)
  target_compile_definitions(tool_commands_test PRIVATE
    SKILLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  foreach(_dep skillab skillab_clusterer_roc skillab_learner_lspi skillab_learner_value_iteration)
    if(TARGET ${_dep})
      add_dependencies(tool_commands_test ${_dep})
    endif()
  endforeach()
endif()
