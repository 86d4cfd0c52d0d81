# Clusterer `roc`: robust online clustering (winner adaptation, merge of the closest pair, a new
# prototype at the latest input) with amnesic weights and the paper's estimation error.
skillab_add_plugin(skillab_clusterer_roc KIND clusterer NAME roc SOURCES src/roc.cpp)
skillab_add_test(roc_test SOURCES test/roc_test.cpp)
if(TARGET roc_test)
  add_dependencies(roc_test skillab_clusterer_roc)
endif()
skillab_add_conformance_test(skillab_clusterer_roc KIND clusterer NAME roc)
