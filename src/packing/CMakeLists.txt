grainlab_add_module(NAME packing
  SOURCES random_placement.cpp servo_compaction.cpp text_packing.cpp specimen.cpp
  PUBLIC_DEPS grainlab::dem grainlab::control grainlab::grading
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
