grainlab_add_test(NAME labdata_tests SOURCES labdata_test.cpp LIBS grainlab::labdata)
