grainlab_add_test(NAME triaxial_tests SOURCES protocol_test.cpp periodic_protocol_test.cpp
  LIBS grainlab::triaxial grainlab::study grainlab::packing grainlab::labdata grainlab::io)

# Whole tests at 1 and 2 threads: serial in ctest, as dem_threads_tests (an oversubscribed OpenMP
# barrier costs a scheduler time slice).
# One label only: gtest_discover_tests flattens a list value: LABELS "unit;threads" came out as
# LABELS unit, a property "threads" = RUN_SERIAL and a stray TRUE, so these never ran serial.
add_executable(triaxial_threads_tests determinism_test.cpp)
target_include_directories(triaxial_threads_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(triaxial_threads_tests PRIVATE grainlab_flags grainlab::triaxial grainlab::study grainlab::packing
  GTest::gtest_main)
gtest_discover_tests(triaxial_threads_tests PROPERTIES LABELS unit RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
