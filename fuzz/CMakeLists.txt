# Fuzz targets of the user-facing readers (README.md). With SKILLAB_FUZZ (clang) each target is a
# libFuzzer program; with the test suite, fuzz_corpus_test runs every target on its seed corpus
# (fuzz/corpus/<target>/) so the corpus, crashing inputs included, is a regression test.
set(SKILLAB_FUZZ_TARGETS config npy store sweep)
set(_fuzz_defs FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

if(SKILLAB_FUZZ)
  foreach(_t ${SKILLAB_FUZZ_TARGETS})
    add_executable(fuzz_${_t} fuzz_${_t}.cpp)
    target_link_libraries(fuzz_${_t} PRIVATE skillab_core skillab_pipeline_static skillab_sweep_static)
    target_compile_definitions(fuzz_${_t} PRIVATE ${_fuzz_defs})
    target_compile_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(SKILLAB_BUILD_TESTS)
  # Each target compiled once more with an entry point of its own name (fuzz_support.hpp).
  set(_entries)
  foreach(_t ${SKILLAB_FUZZ_TARGETS})
    add_library(fuzz_entry_${_t} OBJECT fuzz_${_t}.cpp)
    target_link_libraries(fuzz_entry_${_t} PRIVATE skillab_core skillab_pipeline_static skillab_sweep_static)
    target_compile_definitions(fuzz_entry_${_t} PRIVATE ${_fuzz_defs} FUZZ_ENTRY=fuzz_entry_${_t})
    list(APPEND _entries fuzz_entry_${_t})
  endforeach()
  skillab_add_test(fuzz_corpus_test SOURCES fuzz_corpus_test.cpp LIBRARIES ${_entries})
  if(TARGET fuzz_corpus_test)
    target_compile_definitions(fuzz_corpus_test PRIVATE
      FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
  endif()
endif()
