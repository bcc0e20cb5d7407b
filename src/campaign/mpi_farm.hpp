#pragma once
// A study's or a calibration's jobs over the processes of an MPI run (study::JobFarm over
// Open MPI; docs/scaling.md). grainlab initialises MPI only when an MPI launcher started it
// (mpirun, mpiexec, srun: its environment says so), so a plain `build/grainlab` never touches
// MPI and behaves as without it.
#include <memory>

#include "core/expected.hpp"
#include "study/job_farm.hpp"

namespace grainlab::campaign {

/// True when this process was started by an MPI launcher (Open MPI's OMPI_COMM_WORLD_SIZE,
/// PMIx's PMIX_RANK, PMI's PMI_RANK).
bool launched_by_mpi();

/// The MPI session of this process when an MPI launcher started it (MPI_Init here,
/// MPI_Finalize when the farm is destroyed); nullptr when none did. An error when one did but
/// this grainlab was built without MPI.
Expected<std::unique_ptr<study::JobFarm>> open_mpi_farm(int* argc, char*** argv);

/// True when this grainlab was built with MPI.
bool built_with_mpi();

}  // namespace grainlab::campaign
