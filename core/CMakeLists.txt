# Three libraries, one per layer, each built with hidden symbol visibility: only what carries the
# layer's export macro (skillab/export.hpp, skillab/pipeline/pipeline_export.hpp,
# skillab/sweep/sweep_export.hpp) is in its dynamic symbol table.
#   libskillab           the kernel (src/*.cpp, include/skillab/): plugin ABI and loader, config tree,
#                        composition and overrides, shared types, io, NPY, JSON, hashing, run
#                        directories. Plugins link only this.
#   libskillab_pipeline  the curiosity-skill pipeline (src/pipeline/, include/skillab/pipeline/)
#   libskillab_sweep     `skillab sweep` (src/sweep/, include/skillab/sweep/)
# The pipeline and the sweep are compiled once into object libraries; the shared library and a
# static archive (skillab_pipeline_static, skillab_sweep_static: not installed, built only when a
# test needs it) are made from the same objects, so the layer's own tests reach its internals
# without widening what the shared library exports.
file(GLOB SKILLAB_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(skillab_core SHARED ${SKILLAB_KERNEL_SOURCES})
add_library(skillab::kernel ALIAS skillab_core)
set_target_properties(skillab_core PROPERTIES OUTPUT_NAME skillab EXPORT_NAME kernel
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(skillab_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(skillab_core PUBLIC Eigen3::Eigen spdlog::spdlog nlohmann_json::nlohmann_json PRIVATE yaml-cpp ${CMAKE_DL_LIBS}
  Threads::Threads)
target_compile_definitions(skillab_core PRIVATE
  SKILLAB_INSTALL_PLUGIN_DIR="${SKILLAB_INSTALL_PLUGIN_DIR}"
  SKILLAB_INSTALL_CONFIG_DIR="${SKILLAB_INSTALL_CONFIG_DIR}"
  SKILLAB_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  SKILLAB_VERSION="${PROJECT_VERSION}")
# Eigen's alignment (and so the layout of SceneView, and which allocator frees Eigen's heap blocks) depends
# on the target CPU flags: every plugin must be built with the same -march as the core. The exported target
# passes it on, so out-of-tree plugins built against the installed package match.
if(SKILLAB_NATIVE)
  target_compile_options(skillab_core INTERFACE -march=native)
endif()
install(TARGETS skillab_core EXPORT skillabKernelTargets COMPONENT kernel
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# skillab_layer(<name> <folder> <libraries...>): libskillab_<name> from src/<folder>/*.cpp.
function(skillab_layer name folder)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${folder}/*.cpp)
  add_library(skillab_${name}_objects OBJECT ${_sources})
  set_target_properties(skillab_${name}_objects PROPERTIES
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(skillab_${name}_objects PUBLIC skillab_core ${ARGN})

  add_library(skillab_${name} SHARED $<TARGET_OBJECTS:skillab_${name}_objects>)
  add_library(skillab::${name} ALIAS skillab_${name})
  set_target_properties(skillab_${name} PROPERTIES EXPORT_NAME ${name}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  target_link_libraries(skillab_${name} PUBLIC skillab_core PRIVATE ${ARGN})

  add_library(skillab_${name}_static STATIC EXCLUDE_FROM_ALL $<TARGET_OBJECTS:skillab_${name}_objects>)
  target_link_libraries(skillab_${name}_static PUBLIC skillab_core ${ARGN})
endfunction()

skillab_layer(pipeline pipeline Threads::Threads)
skillab_layer(sweep sweep)
install(TARGETS skillab_pipeline EXPORT skillabPipelineTargets COMPONENT pipeline
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS skillab_sweep EXPORT skillabSweepTargets COMPONENT sweep
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Unit tests of the kernel sit next to it.
if(SKILLAB_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
