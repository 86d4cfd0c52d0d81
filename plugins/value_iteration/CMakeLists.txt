# Learner `value_iteration`: exact value iteration (to a relative tolerance of 1e-12), the reference
# and the swap for `lspi`. Shares the model validation of core's skillab/mdp_model.hpp.
skillab_add_plugin(skillab_learner_value_iteration KIND learner NAME value_iteration
  SOURCES src/value_iteration.cpp)
skillab_add_test(value_iteration_test SOURCES test/value_iteration_test.cpp)
if(TARGET value_iteration_test)
  add_dependencies(value_iteration_test skillab_learner_value_iteration)
endif()
skillab_add_conformance_test(skillab_learner_value_iteration KIND learner NAME value_iteration)
