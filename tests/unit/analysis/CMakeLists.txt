grainlab_add_test(NAME analysis_tests SOURCES results_test.cpp fit_test.cpp LIBS grainlab::analysis)
