# A plugin built outside the skillab tree, against the installed package's kernel alone.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<skillab install prefix> && cmake --build build
#   ctest --test-dir build                # the encoder contract every skillab encoder passes
#   SKILLAB_PLUGIN_PATH=$PWD/build skillab plugins
cmake_minimum_required(VERSION 3.25)
project(frame_mean_encoder LANGUAGES CXX)
find_package(skillab 0.1 REQUIRED COMPONENTS kernel)
skillab_add_plugin(frame_mean KIND encoder NAME frame_mean SOURCES src/frame_mean.cpp)

# The conformance suite installed with skillab (share/skillab/conformance), run on this plugin with
# its group file configs/encoder/frame_mean.yaml. Needs GoogleTest (libgtest-dev).
option(FRAME_MEAN_CONFORMANCE "Build the encoder conformance test" ON)
if(FRAME_MEAN_CONFORMANCE)
  enable_testing()
  skillab_add_conformance_test(frame_mean KIND encoder NAME frame_mean)
endif()
