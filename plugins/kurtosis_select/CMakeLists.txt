# Encoder stage `kurtosis_select`: passes on the input with the lowest running excess kurtosis (a
# label-free choice among several slow features; a two-state signal scores about -2).
skillab_add_plugin(skillab_encoder_kurtosis_select KIND encoder NAME kurtosis_select
  SOURCES src/kurtosis_select.cpp)

skillab_add_test(kurtosis_select_test SOURCES test/kurtosis_select_test.cpp)
if(TARGET kurtosis_select_test)
  add_dependencies(kurtosis_select_test skillab_encoder_kurtosis_select)
endif()
skillab_add_conformance_test(skillab_encoder_kurtosis_select KIND encoder NAME kurtosis_select)
