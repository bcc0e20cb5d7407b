grainlab_add_module(NAME config
  SOURCES config.cpp
  PUBLIC_DEPS grainlab::core
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
