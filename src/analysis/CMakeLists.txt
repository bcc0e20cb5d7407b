find_package(Eigen3 3.4 CONFIG REQUIRED)
grainlab_add_module(NAME analysis
  SOURCES curve.cpp results.cpp fit.cpp results_json.cpp critical_state_line.cpp
  PUBLIC_DEPS grainlab::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS Eigen3::Eigen)
