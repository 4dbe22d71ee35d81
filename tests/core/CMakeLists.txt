# src/core and the detectors: one suite per source file (src/core/foo.cpp -> foo_test.cpp), plus
# property, stress and golden suites.
unstuck_test(ctrnn_test ctrnn_test.cpp)
unstuck_test(portable_math_test portable_math_test.cpp)
unstuck_test(geometry_test geometry_test.cpp)
unstuck_test(detectors_test detectors_test.cpp)
unstuck_test(detector_bank_test detector_bank_test.cpp)
unstuck_test(recurrence_test recurrence_test.cpp)  # docs/spec/recurrence.md, and its lanes
unstuck_test(fit_test fit_test.cpp)  # docs/spec/fitting.md
set_source_files_properties(recurrence_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
unstuck_test(forager_test forager_test.cpp)
unstuck_test(food_test food_test.cpp)
unstuck_test(forager_batch_test forager_batch_test.cpp)
unstuck_test(strategies_test strategies_test.cpp)  # docs/strategies.md
unstuck_test(stats_test stats_test.cpp)
unstuck_test(trial_test trial_test.cpp)
unstuck_test(experiment_test experiment_test.cpp)
unstuck_test(reachability_test reachability_test.cpp)
unstuck_test(arena_families_test arena_families_test.cpp)
unstuck_test(benchmark_test benchmark_test.cpp)  # its rows and summary
# Numerical faults and long, hostile runs of the step.
unstuck_test(forager_numerical_test forager_numerical_test.cpp)
unstuck_test(forager_stress_test forager_stress_test.cpp)

# The condition table, and a table with rows added run through every part (the step at every
# lane width, seeds, results.json, the journal, the figures and the report).
unstuck_test(conditions_test conditions_test.cpp)
target_link_libraries(conditions_test PRIVATE unstuck_render)

# Golden results: per-trial results and final-state hashes pinned at 1, 4 and 8 lanes, native
# and portable.
unstuck_test(golden_test golden_test.cpp)

# The detectors library builds from its own sources: nm finds no symbol of the core, defined or
# referenced, in its archive. The same check run on the core's archive must fail, so that it can.
add_test(NAME DetectorsLibrary.NamesNoCoreSymbol
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DDETECTORS=$<TARGET_FILE:unstuck_detectors>
                 -DCORE=$<TARGET_FILE:unstuck_core> -P ${CMAKE_CURRENT_SOURCE_DIR}/detectors_symbols.cmake)
add_test(NAME DetectorsLibrary.CheckFindsTheCoreInTheCore
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DDETECTORS=$<TARGET_FILE:unstuck_core>
                 -DCORE=$<TARGET_FILE:unstuck_core> -P ${CMAKE_CURRENT_SOURCE_DIR}/detectors_symbols.cmake)
set_tests_properties(DetectorsLibrary.CheckFindsTheCoreInTheCore PROPERTIES
                     PASS_REGULAR_EXPRESSION "has symbols of the core:.*ForagerModel")
