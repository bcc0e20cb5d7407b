grainlab_add_module(NAME schema
  SOURCES material.cpp grading.cpp
  PUBLIC_DEPS grainlab::config grainlab::dem grainlab::grading nlohmann_json::nlohmann_json)
