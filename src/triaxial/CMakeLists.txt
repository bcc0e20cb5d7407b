grainlab_add_module(NAME triaxial
  SOURCES protocol.cpp
  PUBLIC_DEPS grainlab::dem
  PRIVATE_DEPS grainlab::grading grainlab::labdata)
