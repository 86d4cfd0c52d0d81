# The residual module encoder (core/src/residual_encoder.cpp) against a batch regression, with the
# real `incsfa` plugin as the earlier module and as the inner encoder.
skillab_add_test(residual_encoder_test SOURCES residual_test.cpp)
if(TARGET residual_encoder_test AND TARGET skillab_encoder_incsfa)
  add_dependencies(residual_encoder_test skillab_encoder_incsfa)
endif()
