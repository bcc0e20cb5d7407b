grainlab_add_test(NAME study_tests SOURCES study_test.cpp LIBS grainlab::study grainlab::config grainlab::labdata)
grainlab_add_test(NAME study_long_tests SOURCES study_long_test.cpp LIBS grainlab::study grainlab::config LABELS long)
