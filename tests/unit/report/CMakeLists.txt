grainlab_add_test(NAME report_tests SOURCES report_test.cpp csl_figure_test.cpp state_report_test.cpp LIBS grainlab::report)
# Where the browser test keeps its screenshot and DOM dump.
target_compile_definitions(report_tests PRIVATE GRAINLAB_TEST_ARTIFACTS="${CMAKE_CURRENT_BINARY_DIR}/artifacts")
