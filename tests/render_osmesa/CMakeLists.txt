# Renders a grid-world scene with renderer `osmesa` inside the real `skillab` process (`skillab render`),
# so that a new dependency of the program that pulls glvnd's libGL into it (black frames) is caught.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(OpenCV_FOUND AND TARGET skillab AND TARGET skillab_renderer_osmesa AND TARGET skillab_simulator_grid
   AND TARGET skillab_roadmap_grid_trm)
  skillab_add_test(render_osmesa_test SOURCES render_osmesa_test.cpp LIBRARIES ${OpenCV_LIBS}
                   LABELS command integration)
  target_include_directories(render_osmesa_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(render_osmesa_test PRIVATE
    SKILLAB_EXE="$<TARGET_FILE:skillab>"
    RENDER_OSMESA_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/world.yaml")
  add_dependencies(render_osmesa_test skillab skillab_renderer_osmesa skillab_simulator_grid
    skillab_roadmap_grid_trm)
endif()
