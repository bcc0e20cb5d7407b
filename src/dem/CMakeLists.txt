grainlab_add_module(NAME dem
  SOURCES world.cpp world_measures.cpp checkpoint.cpp particle_store.cpp
          neighbor/pair_search.cpp laws/law_registry.cpp
  PUBLIC_DEPS grainlab::core OpenMP::OpenMP_CXX)
