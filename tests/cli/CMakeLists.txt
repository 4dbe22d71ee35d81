# The unstuck program end to end: every command, bad input, interrupts, atomic outputs.
unstuck_test(cli_test cli_test.cpp)
unstuck_test(cli_set_test cli_set_test.cpp)  # --set KEY=VALUE
unstuck_test(cli_strategies_test cli_strategies_test.cpp)  # [strategies.NAME], reproduce --conditions
unstuck_test(cli_recurrence_test cli_recurrence_test.cpp)  # detect --cycle-detector
unstuck_test(cli_fit_test cli_fit_test.cpp)  # detect --fit
unstuck_test(cli_arena_test cli_arena_test.cpp)  # unstuck arena
unstuck_test(cli_bad_input_test cli_bad_input_test.cpp)
unstuck_test(cli_hostile_test cli_hostile_test.cpp)  # hostile input: crashes, hangs, lost files
unstuck_test(cli_interrupt_test cli_interrupt_test.cpp)
target_link_libraries(cli_interrupt_test PRIVATE util)
unstuck_test(cli_atomic_write_test cli_atomic_write_test.cpp)
target_link_libraries(cli_atomic_write_test PRIVATE util)
unstuck_test(cli_benchmark_test cli_benchmark_test.cpp)  # unstuck benchmark
target_link_libraries(cli_benchmark_test PRIVATE util)

# The figures phase of reproduce, run --figure and render.
unstuck_test(figures_test figures_test.cpp)
target_link_libraries(figures_test PRIVATE unstuck_render)

# unstuck view: the replay command (docs/viewer.md).
unstuck_test(cli_view_test cli_view_test.cpp)
