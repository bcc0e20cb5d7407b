grainlab_add_module(NAME plot SOURCES figure.cpp PUBLIC_DEPS grainlab::core)
