grainlab_add_module(NAME io
  SOURCES vtk_writer.cpp provenance.cpp
  PUBLIC_DEPS grainlab::dem nlohmann_json::nlohmann_json)
