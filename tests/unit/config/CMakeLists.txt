grainlab_add_test(NAME config_tests SOURCES config_test.cpp LIBS grainlab::config)
