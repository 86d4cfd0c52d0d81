# Simulator `bullet`: a Bullet 3 humanoid at a table with a cup and an interactor.
# Bullet is found with CMake's FindBullet module (Debian's BulletConfig.cmake has broken paths).
find_package(Bullet QUIET MODULE)
if(NOT BULLET_FOUND)
  message(STATUS "skillab: Bullet not found, simulator `bullet` is not built")
  return()
endif()

skillab_add_plugin(skillab_simulator_bullet KIND simulator NAME bullet
  SOURCES src/bullet_world.cpp src/humanoid.cpp
  LIBRARIES ${BULLET_LIBRARIES})
target_include_directories(skillab_simulator_bullet SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})

# Unit tests of the kinematics (compiled from source) and physics tests through the real plugin.
skillab_add_test(bullet_test SOURCES test/bullet_test.cpp src/humanoid.cpp)
if(TARGET bullet_test)
  target_include_directories(bullet_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/test)
  add_dependencies(bullet_test skillab_simulator_bullet)
  target_compile_definitions(bullet_test PRIVATE
    SKILLAB_BULLET_GROUP_FILE="${PROJECT_SOURCE_DIR}/configs/simulator/bullet.yaml")
endif()
skillab_add_conformance_test(skillab_simulator_bullet KIND simulator NAME bullet SEEDED ROADMAP nes_trm RENDERER osmesa)
