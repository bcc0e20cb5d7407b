# growth_test places its clouds with packing::place_randomly (a test-only use of packing).
grainlab_add_test(NAME control_tests SOURCES stop_rules_test.cpp rest_test.cpp growth_test.cpp
  LIBS grainlab::control grainlab::packing)
