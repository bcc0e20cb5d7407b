grainlab_add_test(NAME core_tests SOURCES vec3_test.cpp eta_test.cpp LIBS grainlab::core)
