grainlab_add_test(NAME packing_tests SOURCES packing_test.cpp LIBS grainlab::packing)
