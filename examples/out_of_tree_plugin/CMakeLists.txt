# A plugin built outside the skillab tree, against the installed package.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<skillab install prefix> && cmake --build build
#   SKILLAB_PLUGIN_PATH=$PWD/build skillab plugins
cmake_minimum_required(VERSION 3.25)
project(frame_mean_encoder LANGUAGES CXX)
find_package(skillab 0.1 REQUIRED)
skillab_add_plugin(frame_mean KIND encoder NAME frame_mean SOURCES src/frame_mean.cpp)
