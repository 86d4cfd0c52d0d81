# Google Benchmark programs: each bench_*.cpp is one program in build/bin. Benchmarks load plugins through
# the PluginLoader (build/lib/skillab/plugins), so they measure the shipped shared objects.
find_package(benchmark REQUIRED)
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE skillab_core benchmark::benchmark)
endforeach()
# The damped-least-squares roadmap the bullet world's benchmark shares with the plugin's tests.
target_include_directories(bench_world_bullet PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# Benchmarks load plugins at run time: building a benchmark builds every plugin first.
get_property(_plugins GLOBAL PROPERTY SKILLAB_PLUGIN_TARGETS)
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  if(_plugins)
    add_dependencies(${_name} ${_plugins})
  endif()
endforeach()
