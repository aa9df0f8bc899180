#pragma once
/// @file
/// Which rank of a data-parallel `vbc train` this process is, and where the ranks meet, from
/// the environment of the launcher (the first that is set wins):
///   1. torchrun: RANK, WORLD_SIZE, LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT; under its
///      static rendezvous (TORCHELASTIC_USE_AGENT_STORE=True) its agent hosts the store, under
///      the prefix /worker/attempt_<TORCHELASTIC_RESTART_COUNT>;
///   2. Open MPI: OMPI_COMM_WORLD_RANK, OMPI_COMM_WORLD_SIZE, OMPI_COMM_WORLD_LOCAL_SIZE;
///   3. Slurm tasks (srun): SLURM_PROCID, SLURM_NTASKS, SLURM_NTASKS_PER_NODE;
///   4. otherwise one process.
/// With 2 and 3, MASTER_ADDR (default 127.0.0.1) and MASTER_PORT (default 29500) name the
/// host and port of rank 0. Slurm array tasks and Kubernetes job indices are separate jobs,
/// not ranks of one training, and are ignored.

#include "vbc/app/loop/shard.hpp"
#include "vbc/policy/trainer.hpp"

namespace vbc::app {

/// @throws std::invalid_argument for a malformed or inconsistent variable, naming it.
policy::DataParallelConfig train_ranks_from_environment(const EnvLookup& env = process_environment());

}  // namespace vbc::app
