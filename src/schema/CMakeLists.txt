grainlab_add_module(NAME schema
  SOURCES material.cpp
  PUBLIC_DEPS grainlab::config grainlab::dem nlohmann_json::nlohmann_json)
