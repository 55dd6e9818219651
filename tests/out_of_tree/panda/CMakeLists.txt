# A robot plugin for another arm, built out of tree against an installed crease: what a user
# with a Franka Emika Panda instead of a Baxter writes (docs/09-bring-your-own-robot.md).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<crease prefix> && cmake --build build
#   CREASE_PLUGIN_PATH=build/plugins crease describe panda
cmake_minimum_required(VERSION 3.16)
project(crease_panda_robot LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(crease REQUIRED)
crease_add_plugin(NAME panda KIND robot SOURCES panda_robot.cpp)
