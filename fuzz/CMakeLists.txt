# Fuzz targets of the user-facing readers (README.md). With SKILLAB_FUZZ (clang) each target is a
# libFuzzer program; with the test suite, fuzz_corpus_test runs every target on its seed corpus
# (fuzz/corpus/<target>/) so the corpus, crashing inputs included, is a regression test.
set(SKILLAB_FUZZ_TARGETS config npy store sweep state apply)
set(_fuzz_defs FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
# fuzz_state and fuzz_apply make the encoder and clusterer plugins of the shipped group files
# (fuzz_plugins.hpp) through the loader, which finds them in the build tree; fuzz_apply also
# compiles the computation of `skillab apply`.
set(_fuzz_plugins skillab_encoder_incsfa skillab_encoder_batch_sfa skillab_encoder_histogram
  skillab_encoder_kurtosis_select skillab_clusterer_roc skillab_clusterer_online_kmeans)
set(_fuzz_sources_apply ${PROJECT_SOURCE_DIR}/runner/apply_rows.cpp)

# fuzz_<t> or fuzz_entry_<t> (`target`) gets what target <t> needs besides its source.
function(_fuzz_setup target t)
  target_compile_definitions(${target} PRIVATE ${_fuzz_defs})
  if(NOT (t STREQUAL "state" OR t STREQUAL "apply"))
    target_link_libraries(${target} PRIVATE skillab_core skillab_pipeline_static skillab_sweep_static)
  else()
    target_link_libraries(${target} PRIVATE skillab_core)
    foreach(_p ${_fuzz_plugins})
      if(TARGET ${_p})
        add_dependencies(${target} ${_p})
      endif()
    endforeach()
  endif()
  if(t STREQUAL "apply")
    target_sources(${target} PRIVATE ${_fuzz_sources_apply})
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/runner)
  endif()
endfunction()

if(SKILLAB_FUZZ)
  foreach(_t ${SKILLAB_FUZZ_TARGETS})
    add_executable(fuzz_${_t} fuzz_${_t}.cpp)
    _fuzz_setup(fuzz_${_t} ${_t})
    target_compile_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(SKILLAB_BUILD_TESTS)
  # Each target compiled once more with an entry point of its own name (fuzz_support.hpp).
  set(_entries)
  foreach(_t ${SKILLAB_FUZZ_TARGETS})
    add_library(fuzz_entry_${_t} OBJECT fuzz_${_t}.cpp)
    _fuzz_setup(fuzz_entry_${_t} ${_t})
    target_compile_definitions(fuzz_entry_${_t} PRIVATE FUZZ_ENTRY=fuzz_entry_${_t})
    list(APPEND _entries fuzz_entry_${_t})
  endforeach()
  skillab_add_test(fuzz_corpus_test SOURCES fuzz_corpus_test.cpp LIBRARIES ${_entries})
  if(TARGET fuzz_corpus_test)
    target_compile_definitions(fuzz_corpus_test PRIVATE
      FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
  endif()
endif()
