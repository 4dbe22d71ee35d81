# The InstalledPackage test (cmake -P): installs the build tree BUILD_DIR into a fresh prefix
# under WORK_DIR, then configures, builds and runs each consumer project in CONSUMER_DIR against
# it with find_package(unstuck CONFIG), using only that prefix. Any step that fails fails the test
# with its output.
#
# Variables: BUILD_DIR, WORK_DIR, CONSUMER_DIR, GENERATOR, CXX_COMPILER, BUILD_TYPE, and
# CXX_FLAGS (flags the installed libraries need from their consumers, e.g. the sanitizers).
foreach(var BUILD_DIR WORK_DIR CONSUMER_DIR GENERATOR CXX_COMPILER BUILD_TYPE)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_installed_package.cmake: ${var} not set")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix "${WORK_DIR}/prefix")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

run_step("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(file include/unstuck/detectors.hpp include/unstuck/error.hpp include/unstuck/forager.hpp
             bin/unstuck)
  if(NOT EXISTS "${prefix}/${file}")
    message(FATAL_ERROR "cmake --install did not install ${file} under ${prefix}")
  endif()
endforeach()
file(GLOB_RECURSE configs "${prefix}/*/unstuckConfig.cmake")
file(GLOB_RECURSE versions "${prefix}/*/unstuckConfigVersion.cmake")
if(NOT configs OR NOT versions)
  message(FATAL_ERROR "cmake --install did not install unstuckConfig.cmake and its version file")
endif()
# Only the two core libraries are installed: the file and figure libraries are the program's.
file(GLOB_RECURSE libraries "${prefix}/*.a" "${prefix}/*.so")
foreach(library ${libraries})
  get_filename_component(name "${library}" NAME)
  if(NOT name MATCHES "^libunstuck_(detectors|core)\\.(a|so)$")
    message(FATAL_ERROR "cmake --install installed ${name}; expected the core libraries only")
  endif()
endforeach()

foreach(consumer detectors core)
  set(build "${WORK_DIR}/${consumer}")
  # CMAKE_FIND_USE_* off: the consumer may find unstuck only in the prefix, not in the build tree
  # through the user package registry or a system-wide install.
  run_step("configuring the ${consumer} consumer"
           ${CMAKE_COMMAND} -S "${CONSUMER_DIR}/${consumer}" -B "${build}" -G "${GENERATOR}"
           -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
           "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_PREFIX_PATH=${prefix}"
           -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
  run_step("building the ${consumer} consumer" ${CMAKE_COMMAND} --build "${build}")
  run_step("running the ${consumer} consumer" "${build}/${consumer}_consumer")
  message(STATUS "${consumer} consumer: ${step_output}")
endforeach()
