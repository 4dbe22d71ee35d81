# The Google Benchmark suite: off by default (-DUNSTUCK_BUILD_BENCH=ON), built and
# smoke-run once by .ci/run. Figures and how to reproduce them: docs/performance.md.
find_package(benchmark REQUIRED)
add_executable(unstuck_bench bench_main.cpp)
target_link_libraries(unstuck_bench PRIVATE unstuck_core unstuck_options benchmark::benchmark)
target_include_directories(unstuck_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/core)  # ForagerBatch

# The stepping driver bench/profile.sh counts instructions of (callgrind), by stage in a
# profiling build (-DUNSTUCK_PROFILE_STAGES); docs/performance.md, "Where a step's instructions go".
add_executable(unstuck_profile profile_main.cpp)
target_link_libraries(unstuck_profile PRIVATE unstuck_core unstuck_options)
target_include_directories(unstuck_profile PRIVATE ${PROJECT_SOURCE_DIR}/src/core)

# Whether a cheaper portable log1p or sin_cos would keep the bits (docs/performance.md).
add_executable(unstuck_math_bits math_bits.cpp)
target_link_libraries(unstuck_math_bits PRIVATE unstuck_options)
target_include_directories(unstuck_math_bits PRIVATE ${PROJECT_SOURCE_DIR}/include)
