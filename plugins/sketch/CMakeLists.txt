# Renderer `sketch`: procedural drawing of any SceneView (no OpenGL), for the fast world.
skillab_add_plugin(skillab_renderer_sketch KIND renderer NAME sketch SOURCES src/sketch.cpp)

skillab_add_test(sketch_test SOURCES test/sketch_test.cpp)
if(TARGET sketch_test)
  add_dependencies(sketch_test skillab_renderer_sketch skillab_simulator_grid skillab_roadmap_grid_trm)
endif()

# The rasteriser's span and noise loops are 16-lane friendly: on CPUs with AVX-512, let the compiler use
# full-width vectors (GCC prefers 256 bits by default). Harmless where AVX-512 is absent.
if(SKILLAB_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-mprefer-vector-width=512 SKILLAB_HAS_PREFER_VECTOR_WIDTH)
  if(SKILLAB_HAS_PREFER_VECTOR_WIDTH)
    target_compile_options(skillab_renderer_sketch PRIVATE -mprefer-vector-width=512)
  endif()
endif()
skillab_add_conformance_test(skillab_renderer_sketch KIND renderer NAME sketch SEEDED)
