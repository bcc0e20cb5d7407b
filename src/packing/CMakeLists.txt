grainlab_add_module(NAME packing SOURCES packing.cpp PUBLIC_DEPS grainlab::dem)
