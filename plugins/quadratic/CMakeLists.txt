# Encoder stage `quadratic`: the inputs and all their pairwise products (SFA-2's expansion), meant
# between a whitening stage and a second slow-feature stage.
skillab_add_plugin(skillab_encoder_quadratic KIND encoder NAME quadratic SOURCES src/quadratic.cpp)

skillab_add_test(quadratic_test SOURCES test/quadratic_test.cpp)
if(TARGET quadratic_test)
  add_dependencies(quadratic_test skillab_encoder_quadratic skillab_encoder_incsfa)
  target_compile_definitions(quadratic_test PRIVATE SKILLAB_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
endif()
skillab_add_conformance_test(skillab_encoder_quadratic KIND encoder NAME quadratic)
