grainlab_add_test(NAME control_tests SOURCES stop_rules_test.cpp LIBS grainlab::control)
