cmake_minimum_required(VERSION 3.25)
project(skillab VERSION 0.1.0 LANGUAGES CXX)

# Build layout: programs in build/bin, plugins in build/lib/skillab/plugins (the same relative layout as an
# install, so the loader finds them next to the program).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(SKILLAB_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/skillab/plugins)

option(SKILLAB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SKILLAB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SKILLAB_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
# SKILLAB_SANITIZE: "address" (AddressSanitizer + UndefinedBehaviorSanitizer) or "thread"
# (ThreadSanitizer) for everything built here; CMakePresets.json has a preset for each.
set(SKILLAB_SANITIZE "" CACHE STRING "Sanitizers: empty, address (ASan + UBSan) or thread (TSan)")
set_property(CACHE SKILLAB_SANITIZE PROPERTY STRINGS "" address thread)
# SKILLAB_SANITIZE_FLAGS keeps the flags for what a test builds on its own (the out-of-tree example,
# which links the instrumented kernel and so needs the same runtime).
set(SKILLAB_SANITIZE_FLAGS "")
if(SKILLAB_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  set(SKILLAB_SANITIZE_FLAGS "-fsanitize=address,undefined -fno-omit-frame-pointer")
elseif(SKILLAB_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  set(SKILLAB_SANITIZE_FLAGS "-fsanitize=thread -fno-omit-frame-pointer")
elseif(NOT SKILLAB_SANITIZE STREQUAL "")
  message(FATAL_ERROR "SKILLAB_SANITIZE is '${SKILLAB_SANITIZE}': use address, thread or leave it empty")
endif()

# SKILLAB_FUZZ: the libFuzzer targets of fuzz/ (clang only); everything is built with ASan + UBSan
# and coverage instrumentation for them. The `fuzz` preset turns it on.
option(SKILLAB_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(SKILLAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SKILLAB_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(NOT SKILLAB_SANITIZE STREQUAL "")
    message(FATAL_ERROR "SKILLAB_FUZZ brings its own sanitizers: leave SKILLAB_SANITIZE empty")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
# The plugins are installed relative to the prefix (so `cmake --install build --prefix P` puts them into
# P/lib/skillab/plugins, where P/bin/skillab and the core library look first); the full path is the
# loader's last resort, the prefix this build was configured for.
set(SKILLAB_INSTALL_PLUGIN_RELDIR ${CMAKE_INSTALL_LIBDIR}/skillab/plugins)
set(SKILLAB_INSTALL_PLUGIN_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/skillab/plugins)
set(SKILLAB_INSTALL_CONFIG_DIR ${CMAKE_INSTALL_FULL_DATADIR}/skillab/configs)

add_compile_options(-Wall -Wextra -Wpedantic)
if(SKILLAB_NATIVE)
  add_compile_options(-march=native)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false positives from its own headers at -O3: -Wmaybe-uninitialized inside the AVX-512
  # intrinsics Eigen inlines under -march=native, and -Wrestrict inside std::string (GCC bug 105329).
  add_compile_options(-Wno-maybe-uninitialized -Wno-restrict)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 QUIET)
find_package(Threads REQUIRED)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SkillabPlugin)

if(SKILLAB_BUILD_TESTS)
  enable_testing()
  # The test binaries labelled `threads` (tests of code that runs threads: the render thread, the
  # run's signal watcher, run_capture), so that a ThreadSanitizer build needs only these
  # (scripts/sanitize.sh --lane tsan).
  add_custom_target(threaded_tests)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(core)
if(SKILLAB_BUILD_TESTS)
  # What every test links (skillab_add_test): temporary directories, the skillab program, shell runs.
  add_library(skillab_test_support STATIC tests/support/support.cpp)
  target_include_directories(skillab_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/support)
  target_link_libraries(skillab_test_support PUBLIC skillab_core)
endif()

# Every folder under plugins/ with a CMakeLists.txt is one plugin.
file(GLOB _plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/plugins/*)
list(SORT _plugin_dirs)
# SKILLAB_PLUGINS (a list of folder names) builds only those; empty builds all.
set(SKILLAB_PLUGINS "" CACHE STRING "Plugin folders to build (empty: all)")
foreach(_dir ${_plugin_dirs})
  get_filename_component(_pname ${_dir} NAME)
  if(SKILLAB_PLUGINS AND NOT _pname IN_LIST SKILLAB_PLUGINS)
    continue()
  endif()
  if(EXISTS ${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()

add_subdirectory(runner)
# `skillab_main`: what the main job (README's first command, configs/experiment/topple.yaml) needs,
# and all that scripts/setup.sh builds: the `skillab` program and the default plugins. Its figures are
# drawn by scripts/plot_run.py (matplotlib), which does not use the Python module.
add_custom_target(skillab_main)
add_dependencies(skillab_main skillab)
foreach(_p skillab_simulator_bullet skillab_renderer_osmesa skillab_roadmap_nes_trm
        skillab_encoder_incsfa skillab_clusterer_roc skillab_learner_lspi)
  if(TARGET ${_p})
    add_dependencies(skillab_main ${_p})
  endif()
endforeach()
# The Python module `skillab` (pybind11; skipped when pybind11-dev is missing).
add_subdirectory(python)
if(SKILLAB_BUILD_TESTS)
  add_subdirectory(tests)
  # The threaded tests run the program and load plugins by name (ShippedConfigs loads every one the
  # shipped configs name): the ThreadSanitizer lane's target builds them all.
  get_property(_plugin_targets GLOBAL PROPERTY SKILLAB_PLUGIN_TARGETS)
  add_dependencies(threaded_tests skillab ${_plugin_targets})
endif()
# Fuzz targets (SKILLAB_FUZZ) and the corpus regression test (fuzz_corpus_test, with the tests).
add_subdirectory(fuzz)
if(SKILLAB_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()

# Installed package: one CMake package `skillab` with a component per library.
#   kernel    libskillab, its headers (include/skillab/*.hpp), the package files, skillab_add_plugin()
#             and the plugin conformance suites (share/skillab/conformance): all a plugin author needs,
#             `find_package(skillab REQUIRED COMPONENTS kernel)`
#   pipeline  libskillab_pipeline and include/skillab/pipeline/
#   sweep     libskillab_sweep and include/skillab/sweep/
#   runtime   the `skillab` program, the plugins, configs, scripts and the Python module
# `cmake --install build` installs all of them; `--component kernel` only the kernel.
include(CMakePackageConfigHelpers)
set(SKILLAB_INSTALL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/skillab)
set(SKILLAB_INSTALL_CONFORMANCE_DIR ${CMAKE_INSTALL_DATADIR}/skillab/conformance)
install(DIRECTORY core/include/skillab/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skillab COMPONENT kernel
  PATTERN pipeline EXCLUDE PATTERN sweep EXCLUDE)
install(DIRECTORY core/include/skillab/pipeline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skillab
  COMPONENT pipeline)
install(DIRECTORY core/include/skillab/sweep DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skillab
  COMPONENT sweep)
install(FILES tests/support/support.hpp tests/support/support.cpp tests/conformance/conformance.hpp
  tests/conformance/conformance.cpp
  tests/conformance/clusterer_conformance.cpp tests/conformance/encoder_conformance.cpp
  tests/conformance/learner_conformance.cpp tests/conformance/renderer_conformance.cpp
  tests/conformance/roadmap_conformance.cpp tests/conformance/simulator_conformance.cpp
  DESTINATION ${SKILLAB_INSTALL_CONFORMANCE_DIR} COMPONENT kernel)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/skillab/configs COMPONENT runtime)
install(DIRECTORY scripts/ DESTINATION ${CMAKE_INSTALL_DATADIR}/skillab/scripts USE_SOURCE_PERMISSIONS
  COMPONENT runtime)
install(EXPORT skillabKernelTargets NAMESPACE skillab:: FILE skillab-kernel-targets.cmake
  DESTINATION ${SKILLAB_INSTALL_CMAKE_DIR} COMPONENT kernel)
install(EXPORT skillabPipelineTargets NAMESPACE skillab:: FILE skillab-pipeline-targets.cmake
  DESTINATION ${SKILLAB_INSTALL_CMAKE_DIR} COMPONENT pipeline)
install(EXPORT skillabSweepTargets NAMESPACE skillab:: FILE skillab-sweep-targets.cmake
  DESTINATION ${SKILLAB_INSTALL_CMAKE_DIR} COMPONENT sweep)
configure_package_config_file(cmake/skillabConfig.cmake.in
  ${CMAKE_BINARY_DIR}/skillabConfig.cmake
  INSTALL_DESTINATION ${SKILLAB_INSTALL_CMAKE_DIR}
  PATH_VARS SKILLAB_INSTALL_PLUGIN_RELDIR SKILLAB_INSTALL_CONFORMANCE_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/skillabConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/skillabConfig.cmake ${CMAKE_BINARY_DIR}/skillabConfigVersion.cmake
  cmake/SkillabPlugin.cmake
  DESTINATION ${SKILLAB_INSTALL_CMAKE_DIR} COMPONENT kernel)
