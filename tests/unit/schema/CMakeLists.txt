grainlab_add_test(NAME schema_tests SOURCES material_test.cpp grading_test.cpp preparation_test.cpp stages_test.cpp LIBS grainlab::schema)
