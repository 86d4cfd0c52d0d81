# Kernel tests: config tree, composition and overrides, the plugin loader (against deliberately broken
# plugins), and the command end to end.
set(TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/skillab/test-plugins)
set(TEST_PLUGIN_DIR_B ${CMAKE_BINARY_DIR}/lib/skillab/test-plugins-b)

# name;output-dir;definitions
set(_variants
  "test_good|${TEST_PLUGIN_DIR}|"
  "test_abi|${TEST_PLUGIN_DIR}|TEST_PLUGIN_ABI=999"
  "test_magic|${TEST_PLUGIN_DIR}|TEST_PLUGIN_MAGIC=0x12345678u"
  "test_size|${TEST_PLUGIN_DIR}|TEST_PLUGIN_SIZE=12"
  "test_nodesc|${TEST_PLUGIN_DIR}|TEST_PLUGIN_NO_DESCRIPTOR"
  "test_kind|${TEST_PLUGIN_DIR}|TEST_PLUGIN_KIND=skillab::PluginKind::Simulator"
  "test_null|${TEST_PLUGIN_DIR}|TEST_PLUGIN_CREATE_NULL"
  "test_throws|${TEST_PLUGIN_DIR}|TEST_PLUGIN_CREATE_THROWS"
  "test_build|${TEST_PLUGIN_DIR}|TEST_PLUGIN_BUILD=\"eigen 3.4.0, align 16/16, cxx11-abi 0\""
  "test_good|${TEST_PLUGIN_DIR_B}|TEST_PLUGIN_VERSION=\"2.0.0\"")
set(_targets)
set(_i 0)
foreach(_v ${_variants})
  string(REPLACE "|" ";" _parts "${_v}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _dir)
  list(GET _parts 2 _def)
  set(_t skillab_test_plugin_${_i})
  math(EXPR _i "${_i} + 1")
  add_library(${_t} MODULE plugins/test_plugin.cpp)
  set_target_properties(${_t} PROPERTIES PREFIX "" OUTPUT_NAME "skillab_encoder_${_name}"
    LIBRARY_OUTPUT_DIRECTORY ${_dir} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(${_t} PRIVATE skillab_core)
  target_compile_definitions(${_t} PRIVATE TEST_PLUGIN_NAME="${_name}")
  if(_def)
    target_compile_definitions(${_t} PRIVATE ${_def})
  endif()
  list(APPEND _targets ${_t})
endforeach()

skillab_add_test(occlusion_test SOURCES occlusion_test.cpp)
# override_list_test reads the pipeline's settings: the test links the pipeline's static archive.
skillab_add_test(core_test SOURCES config_test.cpp compose_test.cpp loader_test.cpp cli_test.cpp
  io_test.cpp json_test.cpp run_dir_test.cpp override_list_test.cpp LIBRARIES skillab_pipeline_static
  LABELS unit threads)
add_dependencies(core_test ${_targets} skillab)
target_compile_definitions(core_test PRIVATE
  TEST_PLUGIN_DIR="${TEST_PLUGIN_DIR}" TEST_PLUGIN_DIR_B="${TEST_PLUGIN_DIR_B}"
  TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SKILLAB_BINARY="${CMAKE_BINARY_DIR}/bin/skillab"
  SKILLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The out-of-tree example: install skillab into a temporary prefix, build the example against it with
# find_package(skillab), and load the result through SKILLAB_PLUGIN_PATH.
add_test(NAME out_of_tree_plugin
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
          -DWORK_DIR=${CMAKE_BINARY_DIR}/out-of-tree-test -DCTEST=${CMAKE_CTEST_COMMAND}
          "-DSANITIZE_FLAGS=${SKILLAB_SANITIZE_FLAGS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_test.cmake)
set_tests_properties(out_of_tree_plugin PROPERTIES TIMEOUT 600 LABELS "command;integration")
