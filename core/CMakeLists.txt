# The kernel library: config tree and reader, plugin loader, shared types and file helpers, and the
# curiosity-skill pipeline.
file(GLOB_RECURSE SKILLAB_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(skillab_core SHARED ${SKILLAB_CORE_SOURCES})
add_library(skillab::core ALIAS skillab_core)
set_target_properties(skillab_core PROPERTIES OUTPUT_NAME skillab EXPORT_NAME core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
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
install(TARGETS skillab_core EXPORT skillabTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Unit tests of the kernel sit next to it.
if(SKILLAB_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
