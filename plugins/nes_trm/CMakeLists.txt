# The xNES task-relevant roadmap (roadmap plugin `nes_trm`).
skillab_add_plugin(skillab_roadmap_nes_trm KIND roadmap NAME nes_trm
  SOURCES src/nes_trm.cpp src/trm.cpp src/xnes.cpp)

# xNES / SNES on known functions (compiled from the sources: internals).
skillab_add_test(nes_trm_xnes_test SOURCES test/xnes_test.cpp src/xnes.cpp)
# The plugin itself, loaded through PluginLoader, on a synthetic humanoid chain.
skillab_add_test(nes_trm_test SOURCES test/nes_trm_test.cpp)
# The roadmap of the bullet simulator's real chain (skipped at run time when that plugin is not built).
skillab_add_test(nes_trm_bullet_test SOURCES test/bullet_chain_test.cpp)

if(TARGET nes_trm_xnes_test)
  target_include_directories(nes_trm_xnes_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  add_dependencies(nes_trm_test skillab_roadmap_nes_trm)
  add_dependencies(nes_trm_bullet_test skillab_roadmap_nes_trm)
  if(TARGET skillab_simulator_bullet)
    add_dependencies(nes_trm_bullet_test skillab_simulator_bullet)
  endif()
endif()
skillab_add_conformance_test(skillab_roadmap_nes_trm KIND roadmap NAME nes_trm SEEDED SIMULATOR bullet)
