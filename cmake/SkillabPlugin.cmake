# skillab_add_plugin(<target> KIND <kind> NAME <name> SOURCES <files...> [LIBRARIES <libs...>])
#
# Builds a plugin shared object named skillab_<kind>_<name>.so with hidden symbol visibility (only the
# descriptor the SKILLAB_PLUGIN macro defines is exported). It links the kernel (libskillab) only.
# Inside the skillab source tree it lands in build/lib/skillab/plugins and is installed with skillab;
# out of tree it links the installed package's skillab::kernel.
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
  if(TARGET skillab::kernel)
    target_link_libraries(${target} PRIVATE skillab::kernel ${P_LIBRARIES})
  else()
    target_link_libraries(${target} PRIVATE skillab_core ${P_LIBRARIES})
  endif()
  set_property(GLOBAL APPEND PROPERTY SKILLAB_PLUGIN_TARGETS ${target})
  if(DEFINED SKILLAB_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SKILLAB_PLUGIN_OUTPUT_DIR})
    install(TARGETS ${target} LIBRARY DESTINATION ${SKILLAB_INSTALL_PLUGIN_RELDIR} COMPONENT runtime)
  endif()
endfunction()

# skillab_add_test(<target> SOURCES <files...> [LIBRARIES <libs...>] [LABELS <labels...>])
# A GoogleTest executable registered with CTest (only inside the skillab tree). LABELS defaults to
# `unit` (in-process, seconds). Tests that run the `skillab` program say `command` and also
# `integration` (single commands) or `e2e` (whole experiments); binaries whose tests take over about
# 10 s each add `slow`; binaries whose tests run threads add `threads` (and join the threaded_tests
# target, what the ThreadSanitizer lane builds). `ctest -L unit` runs the fast ones only; `ctest -LE
# slow` skips the slow ones.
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
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  if("threads" IN_LIST T_LABELS AND TARGET threaded_tests)
    add_dependencies(threaded_tests ${target})
  endif()
  # The labels are set by a script CTest reads after the discovered tests (gtest_discover_tests'
  # PROPERTIES would split a list of several labels into separate properties).
  set(_script ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
  file(WRITE ${_script} "if(${target}_TESTS)\n"
    "  set_tests_properties(\${${target}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_script})
endfunction()

# skillab_add_conformance_test(<plugin-target> KIND <kind> NAME <name> [SEEDED]
#                              [SIMULATOR <name>] [RENDERER <name>] [ROADMAP <name>]
#                              [CONFIG_DIR <dir>])
# The kind's contract tests (tests/conformance/<kind>_conformance.cpp) run on plugin <name>, as the
# test executable <name>_conformance_test labelled `unit` (tests named <name>/<Kind>Conformance.*).
# SEEDED: the plugin draws from its seed, so a different seed must change its output. A simulator
# names the ROADMAP and RENDERER it works with; a roadmap names the SIMULATOR whose chain it covers.
# CONFIG_DIR holds the group files, <kind>/<name>.yaml (default: the skillab tree's configs/, or out of
# tree the calling project's configs/).
# Inside the skillab tree the suites come from tests/conformance (nothing happens unless
# SKILLAB_BUILD_TESTS is on); against the installed package from its share/skillab/conformance
# (SKILLAB_CONFORMANCE_DIR), with GoogleTest found here and the plugin found through
# SKILLAB_PLUGIN_PATH set to the plugin's output directory.
function(skillab_add_conformance_test plugin_target)
  cmake_parse_arguments(C "SEEDED" "KIND;NAME;SIMULATOR;RENDERER;ROADMAP;CONFIG_DIR" "" ${ARGN})
  if(NOT C_KIND OR NOT C_NAME)
    message(FATAL_ERROR "skillab_add_conformance_test(${plugin_target}): KIND and NAME are required")
  endif()
  if(SKILLAB_CONFORMANCE_DIR)
    set(_installed TRUE)
    set(_dir ${SKILLAB_CONFORMANCE_DIR})
    set(_configs ${CMAKE_CURRENT_SOURCE_DIR}/configs)
  else()
    set(_installed FALSE)
    set(_dir ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/../tests/conformance)
    get_filename_component(_configs ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/../configs ABSOLUTE)
    if(NOT SKILLAB_BUILD_TESTS OR NOT TARGET skillab_test_support)
      return()
    endif()
  endif()
  if(NOT EXISTS ${_dir}/${C_KIND}_conformance.cpp)
    message(FATAL_ERROR "skillab_add_conformance_test(${plugin_target}): no suite ${_dir}/${C_KIND}_conformance.cpp")
  endif()
  if(C_CONFIG_DIR)
    get_filename_component(_configs ${C_CONFIG_DIR} ABSOLUTE)
  endif()
  set(_test ${C_NAME}_conformance_test)
  if(_installed AND NOT TARGET skillab_test_support)
    if(NOT TARGET GTest::gtest)
      find_package(GTest REQUIRED)
    endif()
    include(GoogleTest)
    add_library(skillab_test_support STATIC ${_dir}/support.cpp)
    target_include_directories(skillab_test_support PUBLIC ${_dir})
    target_link_libraries(skillab_test_support PUBLIC skillab::kernel)
  endif()
  # The helpers every suite shares are compiled once; the kind's suite once per plugin (its name is
  # a compile definition).
  if(NOT TARGET skillab_conformance)
    add_library(skillab_conformance STATIC ${_dir}/conformance.cpp)
    target_link_libraries(skillab_conformance PUBLIC skillab::kernel skillab_test_support GTest::gtest)
    target_include_directories(skillab_conformance PUBLIC ${_dir})
    target_compile_definitions(skillab_conformance PRIVATE SKILLAB_CONFORMANCE_CONFIG_DIR="${_configs}")
  endif()
  if(_installed)
    add_executable(${_test} ${_dir}/${C_KIND}_conformance.cpp)
    target_link_libraries(${_test} PRIVATE skillab_conformance GTest::gtest GTest::gtest_main)
    get_target_property(_plugin_dir ${plugin_target} LIBRARY_OUTPUT_DIRECTORY)
    if(NOT _plugin_dir)
      set(_plugin_dir ${CMAKE_CURRENT_BINARY_DIR})
    endif()
    gtest_discover_tests(${_test} DISCOVERY_TIMEOUT 60
      PROPERTIES TIMEOUT 600 ENVIRONMENT "SKILLAB_PLUGIN_PATH=${_plugin_dir}")
  else()
    skillab_add_test(${_test} SOURCES ${_dir}/${C_KIND}_conformance.cpp LIBRARIES skillab_conformance
                     LABELS unit)
  endif()
  set(_seeded 0)
  if(C_SEEDED)
    set(_seeded 1)
  endif()
  target_compile_definitions(${_test} PRIVATE
    SKILLAB_CONFORMANCE_ID=${C_NAME}
    SKILLAB_CONFORMANCE_NAME="${C_NAME}"
    SKILLAB_CONFORMANCE_GROUP_FILE="${_configs}/${C_KIND}/${C_NAME}.yaml"
    SKILLAB_CONFORMANCE_CONFIG_DIR="${_configs}"
    SKILLAB_CONFORMANCE_SEEDED=${_seeded}
    SKILLAB_CONFORMANCE_SIMULATOR="${C_SIMULATOR}"
    SKILLAB_CONFORMANCE_RENDERER="${C_RENDERER}"
    SKILLAB_CONFORMANCE_ROADMAP="${C_ROADMAP}")
  add_dependencies(${_test} ${plugin_target})
  # The partners are loaded at run time: build them first when they are part of this build (checked
  # once every plugin folder has been read).
  set(_partners "")
  foreach(_p simulator_${C_SIMULATOR} renderer_${C_RENDERER} roadmap_${C_ROADMAP})
    if(NOT _p MATCHES "_$")
      list(APPEND _partners skillab_${_p})
    endif()
  endforeach()
  if(_partners)
    cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY \"${PROJECT_SOURCE_DIR}\"
      CALL _skillab_conformance_partners ${_test} ${_partners})")
  endif()
endfunction()

function(_skillab_conformance_partners test)
  foreach(_p ${ARGN})
    if(TARGET ${_p})
      add_dependencies(${test} ${_p})
    endif()
  endforeach()
endfunction()
