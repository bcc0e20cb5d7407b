grainlab_add_module(NAME schema
  SOURCES material.cpp grading.cpp outputs.cpp preparation.cpp specimen.cpp stages.cpp
  PUBLIC_DEPS grainlab::config grainlab::dem grainlab::grading grainlab::packing grainlab::triaxial nlohmann_json::nlohmann_json)
