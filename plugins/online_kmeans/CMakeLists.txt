# Clusterer `online_kmeans`: sequential k-means with a fixed k and learning rate.
skillab_add_plugin(skillab_clusterer_online_kmeans KIND clusterer NAME online_kmeans
  SOURCES src/online_kmeans.cpp)
skillab_add_test(online_kmeans_test SOURCES test/online_kmeans_test.cpp)
if(TARGET online_kmeans_test)
  add_dependencies(online_kmeans_test skillab_clusterer_online_kmeans)
endif()
skillab_add_conformance_test(skillab_clusterer_online_kmeans KIND clusterer NAME online_kmeans)
