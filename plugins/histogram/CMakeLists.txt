# Encoder stage `histogram`: per-camera gray-level histograms (a shift-insensitive preprocessing stage).
skillab_add_plugin(skillab_encoder_histogram KIND encoder NAME histogram SOURCES src/histogram.cpp)

skillab_add_test(histogram_test SOURCES test/histogram_test.cpp)
if(TARGET histogram_test)
  add_dependencies(histogram_test skillab_encoder_histogram skillab_encoder_incsfa)
  target_compile_definitions(histogram_test PRIVATE SKILLAB_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
endif()
skillab_add_conformance_test(skillab_encoder_histogram KIND encoder NAME histogram)
