# NLopt (Debian libnlopt-cxx-dev): the bounded derivative-free optimisers. Found here, where it is
# used; its CMake package gives the imported target NLopt::nlopt (nlopt.hpp wraps the C API).
find_package(NLopt CONFIG REQUIRED)
grainlab_add_module(NAME calibration
  SOURCES parameters.cpp eval_log.cpp optimiser.cpp misfit.cpp config_reader.cpp calibration.cpp
  PUBLIC_DEPS grainlab::core grainlab::analysis grainlab::config grainlab::study grainlab::dem nlohmann_json::nlohmann_json
  PRIVATE_DEPS grainlab::labdata grainlab::io grainlab::packing grainlab::plot grainlab::grading grainlab::schema NLopt::nlopt)
