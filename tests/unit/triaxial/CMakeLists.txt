grainlab_add_test(NAME triaxial_tests SOURCES protocol_test.cpp
  LIBS grainlab::triaxial grainlab::study grainlab::packing grainlab::labdata grainlab::io)
