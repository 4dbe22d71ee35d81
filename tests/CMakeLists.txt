find_package(GTest REQUIRED)
include(GoogleTest)

# The suites mirror the source tree: tests/core for src/core (and the detectors), tests/app for
# src/app, tests/render for src/render, tests/cli for the program end to end, tests/python for
# the Python package (pytest, run by scripts/test.sh). Shared fixtures are in tests/support.

# unstuck_test(NAME sources...): one GoogleTest executable, its tests discovered by ctest.
# Whole-program tests find the CLI through the UNSTUCK_BIN compile definition.
function(unstuck_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE unstuck_io GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${UNSTUCK_TESTS_DIR}/support
                                             ${PROJECT_SOURCE_DIR}/src/core)
  target_compile_definitions(${name} PRIVATE
    UNSTUCK_BIN="$<TARGET_FILE:unstuck>"
    UNSTUCK_TEST_DATA="${UNSTUCK_TESTS_DIR}/data")
  add_dependencies(${name} unstuck)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
set(UNSTUCK_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(app)
add_subdirectory(render)
add_subdirectory(cli)

# The CMake package: install this build into a temporary prefix and build and run two programs
# that find it with find_package(unstuck): one using unstuck::detectors alone, one
# unstuck::core. The installed libraries carry none of the project's compile options, so a
# sanitizer build hands its sanitizer flags to the consumers.
set(consumer_flags "")
if(UNSTUCK_SANITIZE)
  set(consumer_flags "-fsanitize=address,undefined -fno-sanitize-recover=all")
endif()
if(UNSTUCK_BUILD_FUZZ)
  set(consumer_flags "-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all")
endif()
add_test(NAME InstalledPackage
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed_package
                 -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DBUILD_TYPE=$<IF:$<BOOL:$<CONFIG>>,$<CONFIG>,Release>
                 "-DCXX_FLAGS=${consumer_flags}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_installed_package.cmake)
set_tests_properties(InstalledPackage PROPERTIES TIMEOUT 300)
