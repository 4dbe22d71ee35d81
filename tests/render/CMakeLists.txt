# src/render: figures and report.html.
foreach(suite figure_test arena_figure_test path_record_test figure_set_test times_figure_test
              report_test timeline_figure_test)
  unstuck_test(${suite} ${suite}.cpp)
  target_link_libraries(${suite} PRIVATE unstuck_render)
endforeach()

# The replay page of unstuck view (docs/viewer.md).
unstuck_test(replay_test replay_test.cpp)
target_link_libraries(replay_test PRIVATE unstuck_render)
