grainlab_add_test(NAME dem_tests
  SOURCES impact_test.cpp tangential_test.cpp energy_test.cpp frame_test.cpp
          neighbor_test.cpp validation_test.cpp porosity_test.cpp region_test.cpp
          periodic_test.cpp hertz_test.cpp rolling_test.cpp
  LIBS grainlab::dem grainlab::control)  # control: the cell servo of periodic_test

# Tests that run two OpenMP threads: serial in ctest, so that they never share the 2 cores with
# another test (an oversubscribed OpenMP barrier costs a scheduler time slice).
# One label only: gtest_discover_tests flattens a list value: LABELS "unit;threads" came out as
# LABELS unit, a property "threads" = RUN_SERIAL and a stray TRUE, so these never ran serial.
add_executable(dem_threads_tests determinism_test.cpp balance_test.cpp)
target_link_libraries(dem_threads_tests PRIVATE grainlab_flags grainlab::dem grainlab::control GTest::gtest_main)
target_include_directories(dem_threads_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
gtest_discover_tests(dem_threads_tests PROPERTIES LABELS unit RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
