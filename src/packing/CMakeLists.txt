grainlab_add_module(NAME packing
  SOURCES random_placement.cpp servo_compaction.cpp text_packing.cpp
  PUBLIC_DEPS grainlab::dem grainlab::grading)
