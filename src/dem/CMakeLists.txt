grainlab_add_module(NAME dem SOURCES world.cpp PUBLIC_DEPS grainlab::core OpenMP::OpenMP_CXX)
