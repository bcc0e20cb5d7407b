grainlab_add_module(NAME triaxial
  SOURCES protocol.cpp
  PUBLIC_DEPS grainlab::dem grainlab::control
  PRIVATE_DEPS grainlab::grading grainlab::labdata)
