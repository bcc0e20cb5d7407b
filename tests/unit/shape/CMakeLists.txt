grainlab_add_test(NAME shape_tests
  SOURCES geometry_test.cpp segment_test.cpp pipeline_test.cpp
  LIBS grainlab::shape)
