# Encoder stage `ccipca`: online whitening by candid covariance-free incremental PCA, the first
# stage of a hierarchy (configs/encoder/ccipca_quadratic_sfa.yaml).
skillab_add_plugin(skillab_encoder_ccipca KIND encoder NAME ccipca SOURCES src/ccipca.cpp)

skillab_add_test(ccipca_test SOURCES test/ccipca_test.cpp)
if(TARGET ccipca_test)
  add_dependencies(ccipca_test skillab_encoder_ccipca)
endif()
skillab_add_conformance_test(skillab_encoder_ccipca KIND encoder NAME ccipca)
