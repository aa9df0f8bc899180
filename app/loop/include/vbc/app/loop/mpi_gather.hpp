#pragma once
/// @file
/// Under `mpirun`, rank 0 collects every rank's part of an evaluation with MPI's own gather
/// (MPI_Gather of the sizes, MPI_Gatherv of the texts), so it can write the merged report
/// itself. MPI is initialised only here, after the episodes ran (and after any --jobs worker
/// was forked: Open MPI does not support fork() after MPI_Init), and finalised at once.

#include <optional>
#include <string>
#include <vector>

namespace vbc::app {

/// True when this vbc was built with MPI (the set-up script installs Open MPI).
bool mpi_available();

/// Gathers `text` of every rank of MPI_COMM_WORLD at rank 0. @returns on rank 0 the texts in
/// rank order; on the other ranks nothing.
/// @throws std::runtime_error when vbc was built without MPI or an MPI call fails.
std::optional<std::vector<std::string>> mpi_gather_at_root(const std::string& text);

}  // namespace vbc::app
