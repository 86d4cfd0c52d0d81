# skillab_add_plugin(<target> KIND <kind> NAME <name> SOURCES <files...> [LIBRARIES <libs...>])
#
# Builds a plugin shared object named skillab_<kind>_<name>.so with hidden symbol visibility (only the
# descriptor the SKILLAB_PLUGIN macro defines is exported). Inside the skillab source tree it lands in
# build/lib/skillab/plugins and is installed with skillab; out of tree it links the installed package.
function(skillab_add_plugin target)
  cmake_parse_arguments(P "" "KIND;NAME" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT P_KIND OR NOT P_NAME OR NOT P_SOURCES)
    message(FATAL_ERROR "skillab_add_plugin(${target}): KIND, NAME and SOURCES are required")
  endif()
  set(_kinds simulator renderer encoder clusterer learner roadmap)
  if(NOT P_KIND IN_LIST _kinds)
    message(FATAL_ERROR "skillab_add_plugin(${target}): KIND must be one of ${_kinds}, got '${P_KIND}'")
  endif()
  add_library(${target} MODULE ${P_SOURCES})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "skillab_${P_KIND}_${P_NAME}"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_compile_features(${target} PRIVATE cxx_std_20)
  if(TARGET skillab::core)
    target_link_libraries(${target} PRIVATE skillab::core ${P_LIBRARIES})
  else()
    target_link_libraries(${target} PRIVATE skillab_core ${P_LIBRARIES})
  endif()
  set_property(GLOBAL APPEND PROPERTY SKILLAB_PLUGIN_TARGETS ${target})
  if(DEFINED SKILLAB_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SKILLAB_PLUGIN_OUTPUT_DIR})
    install(TARGETS ${target} LIBRARY DESTINATION ${SKILLAB_INSTALL_PLUGIN_DIR})
  endif()
endfunction()

# skillab_add_test(<target> SOURCES <files...> [LIBRARIES <libs...>] [LABELS <labels...>])
# A GoogleTest executable registered with CTest (only inside the skillab tree). LABELS defaults to
# `unit` (in-process, seconds); tests that run the `skillab` program or whole experiments say
# `command` (`ctest -L unit` runs the fast ones only).
function(skillab_add_test target)
  cmake_parse_arguments(T "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT SKILLAB_BUILD_TESTS)
    return()
  endif()
  add_executable(${target} ${T_SOURCES})
  target_link_libraries(${target} PRIVATE skillab_core skillab_test_support GTest::gtest
    GTest::gtest_main ${T_LIBRARIES})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS "${T_LABELS}")
endfunction()
