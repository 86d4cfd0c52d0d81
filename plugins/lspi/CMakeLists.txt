# Learner `lspi`: model-based least-squares policy iteration (LSTD-Q with the model).
skillab_add_plugin(skillab_learner_lspi KIND learner NAME lspi SOURCES src/lspi.cpp)
skillab_add_test(lspi_test SOURCES test/lspi_test.cpp)
if(TARGET lspi_test)
  add_dependencies(lspi_test skillab_learner_lspi skillab_learner_value_iteration)
endif()
skillab_add_conformance_test(skillab_learner_lspi KIND learner NAME lspi)
