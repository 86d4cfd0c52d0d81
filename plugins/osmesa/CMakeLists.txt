# Renderer `osmesa`: offscreen OpenGL through OSMesa. Links OSMesa alone: glvnd's libGL/libOpenGL (and GLU,
# which pulls libGL in) must never be linked, or the GL calls bind to the wrong library and frames go black.
include(FindPkgConfig)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

skillab_add_plugin(skillab_renderer_osmesa KIND renderer NAME osmesa
  SOURCES src/osmesa_renderer.cpp
  LIBRARIES PkgConfig::OSMESA)

skillab_add_test(osmesa_test SOURCES test/osmesa_test.cpp LABELS unit threads)
if(TARGET osmesa_test)
  add_dependencies(osmesa_test skillab_renderer_osmesa)
  target_compile_definitions(osmesa_test PRIVATE
    OSMESA_GROUP_FILE="${PROJECT_SOURCE_DIR}/configs/renderer/osmesa.yaml")
endif()
skillab_add_conformance_test(skillab_renderer_osmesa KIND renderer NAME osmesa)
