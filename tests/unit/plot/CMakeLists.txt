grainlab_add_test(NAME plot_tests SOURCES figure_test.cpp LIBS grainlab::plot)
