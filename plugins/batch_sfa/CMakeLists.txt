# Encoder `batch_sfa`: exact linear SFA over a sliding window or all data seen (the reference for `incsfa`).
skillab_add_plugin(skillab_encoder_batch_sfa KIND encoder NAME batch_sfa SOURCES src/batch_sfa.cpp)

skillab_add_test(batch_sfa_test SOURCES test/batch_sfa_test.cpp)
if(TARGET batch_sfa_test)
  add_dependencies(batch_sfa_test skillab_encoder_batch_sfa)
  target_compile_definitions(batch_sfa_test PRIVATE SKILLAB_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
endif()
skillab_add_conformance_test(skillab_encoder_batch_sfa KIND encoder NAME batch_sfa)
