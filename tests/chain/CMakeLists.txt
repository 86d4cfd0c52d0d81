# Encoder chains: built by Components from a config section, trained, saved and loaded whole, with
# the real `histogram` and `incsfa` plugins (found in build/lib/skillab/plugins next to build/bin).
skillab_add_test(encoder_chain_test SOURCES chain_test.cpp)
if(TARGET encoder_chain_test)
  foreach(_dep skillab_encoder_histogram skillab_encoder_incsfa skillab_encoder_batch_sfa)
    if(TARGET ${_dep})
      add_dependencies(encoder_chain_test ${_dep})
    endif()
  endforeach()
endif()
