# A program outside the unstuck tree that uses the installed detectors only (the InstalledPackage
# test builds it against a temporary install prefix).
cmake_minimum_required(VERSION 3.25)
project(unstuck_detectors_consumer LANGUAGES CXX)

find_package(unstuck 0.1 CONFIG REQUIRED)

# The detectors package promises no simulation and no threads: refuse it if its link interface
# says otherwise.
get_target_property(deps unstuck::detectors INTERFACE_LINK_LIBRARIES)
if(deps AND deps MATCHES "Threads|pthread|unstuck::core")
  message(FATAL_ERROR "unstuck::detectors links ${deps}; expected the standard library only")
endif()

add_executable(detectors_consumer main.cpp)
target_link_libraries(detectors_consumer PRIVATE unstuck::detectors)
