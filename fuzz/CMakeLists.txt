# libFuzzer targets (clang only; configure with -DUNSTUCK_BUILD_FUZZ=ON, see scripts/fuzz.sh and
# docs/robustness.md). The libraries are instrumented by the top-level options.
foreach(target scenario_toml_fuzz detect_log_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE unstuck_io)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
