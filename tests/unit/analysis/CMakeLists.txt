find_package(Eigen3 3.4 CONFIG REQUIRED)  # critical_state_line_test derives its noise tolerance with it
grainlab_add_test(NAME analysis_tests SOURCES results_test.cpp fit_test.cpp critical_state_line_test.cpp
  LIBS grainlab::analysis Eigen3::Eigen)
