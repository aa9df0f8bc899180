#include "vbc/app/loop/train_ranks.hpp"

#include <stdexcept>

namespace vbc::app {

policy::DataParallelConfig train_ranks_from_environment(const EnvLookup& env) {
  policy::DataParallelConfig p;
  auto number_or = [&](const std::string& name, int fallback) {
    const auto v = env(name);
    return v ? parse_count(*v, name) : fallback;
  };
  if (env("RANK") || env("WORLD_SIZE")) {
    if (!env("RANK") || !env("WORLD_SIZE")) throw std::invalid_argument("RANK and WORLD_SIZE must be set together");
    p.rank = number_or("RANK", 0);
    p.world_size = number_or("WORLD_SIZE", 1);
    p.local_world_size = number_or("LOCAL_WORLD_SIZE", 1);
    p.agent_store = env("TORCHELASTIC_USE_AGENT_STORE").value_or("") == "True";
    if (p.agent_store) p.store_prefix = "/worker/attempt_" + env("TORCHELASTIC_RESTART_COUNT").value_or("0");
  } else {
    // Open MPI and srun exactly as --shard reads them; the job-array kinds are not ranks.
    const EnvLookup ranks_only = [&env](const std::string& name) -> std::optional<std::string> {
      if (name == "SLURM_ARRAY_TASK_ID" || name == "JOB_COMPLETION_INDEX") return std::nullopt;
      return env(name);
    };
    const Shard s = shard_from_environment(ranks_only);
    p.rank = s.index;
    p.world_size = s.count;
    if (s.source == "mpi") p.local_world_size = number_or("OMPI_COMM_WORLD_LOCAL_SIZE", 1);
    if (s.source == "slurm-tasks") p.local_world_size = number_or("SLURM_NTASKS_PER_NODE", 1);
  }
  if (p.world_size < 1 || p.rank >= p.world_size) {
    throw std::invalid_argument("rank " + std::to_string(p.rank) + " of world size " + std::to_string(p.world_size) +
                                ". Violated constraint: 0 <= rank < world size");
  }
  if (p.local_world_size < 1 || p.local_world_size > p.world_size) p.local_world_size = 1;
  p.master_addr = env("MASTER_ADDR").value_or(p.master_addr);
  p.master_port = number_or("MASTER_PORT", p.master_port);
  return p;
}

}  // namespace vbc::app
