grainlab_add_test(NAME packing_tests SOURCES packing_test.cpp LIBS grainlab::packing)
grainlab_add_test(NAME packing_long_tests SOURCES packing_long_test.cpp LIBS grainlab::packing LABELS long)
