# campaign: jobs over the processes of an MPI run (Open MPI from Debian; optional at build time).
grainlab_add_module(NAME campaign SOURCES mpi_farm.cpp
  PUBLIC_DEPS grainlab::core grainlab::study
  PRIVATE_DEPS grainlab::io nlohmann_json::nlohmann_json)
if(GRAINLAB_WITH_MPI)
  target_link_libraries(grainlab_campaign PRIVATE MPI::MPI_C)
  # OMPI_SKIP_MPICXX: mpi.h in C++ would pull in Open MPI's deprecated C++ bindings (libmpi_cxx).
  target_compile_definitions(grainlab_campaign PRIVATE GRAINLAB_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
