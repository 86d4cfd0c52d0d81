# Encoder `incsfa`: incremental slow feature analysis (CCIPCA whitening + sequential MCA).
skillab_add_plugin(skillab_encoder_incsfa KIND encoder NAME incsfa SOURCES src/incsfa.cpp)
# The hot loops are vectorised reductions (`#pragma omp simd reduction`); no OpenMP runtime is used.
target_compile_options(skillab_encoder_incsfa PRIVATE -fopenmp-simd -mprefer-vector-width=512)

skillab_add_test(incsfa_test SOURCES test/incsfa_test.cpp)
if(TARGET incsfa_test)
  add_dependencies(incsfa_test skillab_encoder_incsfa)
  target_compile_definitions(incsfa_test PRIVATE SKILLAB_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
endif()
skillab_add_conformance_test(skillab_encoder_incsfa KIND encoder NAME incsfa)
