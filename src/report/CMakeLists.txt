grainlab_add_module(NAME report
  SOURCES report.cpp csl_figure.cpp
  PUBLIC_DEPS grainlab::labdata grainlab::analysis grainlab::plot grainlab::core nlohmann_json::nlohmann_json)
