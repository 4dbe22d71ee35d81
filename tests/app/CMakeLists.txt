# src/app: files in and out.
unstuck_test(scenario_toml_test scenario_toml_test.cpp)
unstuck_test(scenario_settings_test scenario_settings_test.cpp)  # apply_settings: --set
unstuck_test(csv_test csv_test.cpp)
unstuck_test(results_json_test results_json_test.cpp)
unstuck_test(journal_test journal_test.cpp)
unstuck_test(toml_guard_test toml_guard_test.cpp)

# unstuck evaluate: labels, detector sweeps, detectors.json and evaluate.html.
unstuck_test(evaluate_test evaluate_test.cpp)
target_link_libraries(evaluate_test PRIVATE unstuck_render)
