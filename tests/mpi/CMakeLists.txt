# Studies over MPI through the CLI (mpirun -np 3 --oversubscribe on this machine): label "mpi".
# As root, Open MPI's mpirun needs the two OMPI_ALLOW_RUN_AS_ROOT variables.
find_program(GRAINLAB_MPIRUN mpirun)
if(GRAINLAB_WITH_MPI AND GRAINLAB_MPIRUN AND TARGET grainlab)
  add_test(NAME mpi.campaign COMMAND /usr/bin/python3 -m unittest -v test_mpi WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(mpi.campaign PROPERTIES LABELS mpi TIMEOUT 900
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;GRAINLAB_CLI=$<TARGET_FILE:grainlab>;GRAINLAB_MPIRUN=${GRAINLAB_MPIRUN};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
