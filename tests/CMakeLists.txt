find_package(GTest REQUIRED)
include(GoogleTest)

# unstuck_test(NAME sources...): one GoogleTest executable, its tests discovered by ctest.
# Whole-program tests find the CLI through the UNSTUCK_BIN compile definition.
function(unstuck_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE unstuck_io GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/core)
  target_compile_definitions(${name} PRIVATE
    UNSTUCK_BIN="$<TARGET_FILE:unstuck>"
    UNSTUCK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_dependencies(${name} unstuck)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Each module's suite mirrors its source file: src/core/foo.cpp -> tests/foo_test.cpp.
unstuck_test(ctrnn_test ctrnn_test.cpp)
unstuck_test(portable_math_test portable_math_test.cpp)
unstuck_test(geometry_test geometry_test.cpp)
unstuck_test(detectors_test detectors_test.cpp)
unstuck_test(detector_bank_test detector_bank_test.cpp)
unstuck_test(recurrence_test recurrence_test.cpp)  # docs/spec/recurrence.md, and its lanes
set_source_files_properties(recurrence_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
unstuck_test(forager_test forager_test.cpp)
unstuck_test(forager_batch_test forager_batch_test.cpp)
unstuck_test(strategies_test strategies_test.cpp)  # docs/strategies.md
unstuck_test(cli_test cli_test.cpp)
unstuck_test(cli_set_test cli_set_test.cpp)  # --set KEY=VALUE
unstuck_test(cli_strategies_test cli_strategies_test.cpp)  # [strategies.NAME], reproduce --conditions
unstuck_test(cli_recurrence_test cli_recurrence_test.cpp)  # detect --cycle-detector
unstuck_test(stats_test stats_test.cpp)
unstuck_test(trial_test trial_test.cpp)
unstuck_test(experiment_test experiment_test.cpp)
unstuck_test(scenario_toml_test scenario_toml_test.cpp)
unstuck_test(scenario_settings_test scenario_settings_test.cpp)  # apply_settings: --set
unstuck_test(csv_test csv_test.cpp)
unstuck_test(results_json_test results_json_test.cpp)

# Bad input, interruptions and numerical faults (issue 5).
unstuck_test(journal_test journal_test.cpp)
unstuck_test(cli_interrupt_test cli_interrupt_test.cpp)
target_link_libraries(cli_interrupt_test PRIVATE util)
unstuck_test(cli_bad_input_test cli_bad_input_test.cpp)
unstuck_test(cli_hostile_test cli_hostile_test.cpp)  # hostile input: crashes, hangs, lost files
unstuck_test(forager_numerical_test forager_numerical_test.cpp)
unstuck_test(forager_stress_test forager_stress_test.cpp)
unstuck_test(cli_atomic_write_test cli_atomic_write_test.cpp)
unstuck_test(toml_guard_test toml_guard_test.cpp)
unstuck_test(reachability_test reachability_test.cpp)
target_link_libraries(cli_atomic_write_test PRIVATE util)
unstuck_test(arena_families_test arena_families_test.cpp)  # issue 15: arena families
unstuck_test(cli_arena_test cli_arena_test.cpp)  # unstuck arena
unstuck_test(cli_benchmark_test cli_benchmark_test.cpp)  # unstuck benchmark
target_link_libraries(cli_benchmark_test PRIVATE util)
unstuck_test(benchmark_test benchmark_test.cpp)  # its rows and summary

# Figures and report.html (issue 3).
foreach(suite figure_test arena_figure_test path_record_test figure_set_test times_figure_test report_test
              figures_test timeline_figure_test)
  unstuck_test(${suite} ${suite}.cpp)
  target_link_libraries(${suite} PRIVATE unstuck_render)
endforeach()

# The condition table, and a table with rows added run through every part (issue 14).
unstuck_test(conditions_test conditions_test.cpp)
target_link_libraries(conditions_test PRIVATE unstuck_render)

# unstuck evaluate: labels, detector sweeps, detectors.json and evaluate.html (issue 16).
unstuck_test(evaluate_test evaluate_test.cpp)
target_link_libraries(evaluate_test PRIVATE unstuck_render)

# Golden results: per-trial results and final-state hashes pinned before the speed work (issue 4).
unstuck_test(golden_test golden_test.cpp)

# The CMake package (issue 14): install this build into a temporary prefix and build and run two
# programs that find it with find_package(unstuck): one using unstuck::detectors alone, one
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
