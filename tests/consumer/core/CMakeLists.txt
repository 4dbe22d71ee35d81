# A program outside the unstuck tree that runs the installed simulation (the InstalledPackage
# test builds it against a temporary install prefix).
cmake_minimum_required(VERSION 3.25)
project(unstuck_core_consumer LANGUAGES CXX)

find_package(unstuck 0.1 CONFIG REQUIRED)

add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE unstuck::core)
