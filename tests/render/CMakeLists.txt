# End-to-end tests of `skillab render` on the fast world (grid + sketch + grid_trm), run as a subprocess.
skillab_add_test(render_command_test SOURCES render_command_test.cpp LABELS command integration)
if(TARGET render_command_test)
  add_dependencies(render_command_test skillab skillab_simulator_grid skillab_renderer_sketch
    skillab_roadmap_grid_trm)
  # The runner writes PNG/video only when it links OpenCV (runner/CMakeLists.txt makes the same test).
  find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs videoio)
  if(OpenCV_FOUND)
    target_compile_definitions(render_command_test PRIVATE RENDER_TEST_OPENCV=1)
  endif()
endif()
