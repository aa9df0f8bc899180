#pragma once
/// @file
/// Which part of a run of many episodes this process does: shard `index` of `count` owns the
/// episodes whose ordinal k (0 for the first seed) satisfies k % count == index, so a shard's
/// episodes, and therefore its results, do not depend on how many shards there are.
///
/// The shard comes from `--shard i/N` or from the environment of the engine that launched the
/// process, in this order (the first that is set wins):
///   1. Slurm job arrays: SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT (and _MIN, _STEP);
///   2. Kubernetes Indexed Jobs: JOB_COMPLETION_INDEX, with the count in VBC_SHARD_COUNT
///      (Kubernetes does not expose `completions` to the pod);
///   3. Open MPI: OMPI_COMM_WORLD_RANK, OMPI_COMM_WORLD_SIZE;
///   4. Slurm tasks (srun): SLURM_PROCID, SLURM_NTASKS;
///   5. otherwise 0/1: the whole run.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace vbc::app {

struct Shard {
  int index = 0;  ///< 0 .. count-1
  int count = 1;  ///< >= 1
  std::string source = "default";  ///< where it came from: "--shard", "slurm-array", ...

  bool owns(std::size_t ordinal) const { return ordinal % std::size_t(count) == std::size_t(index); }
  bool whole() const { return count == 1; }
  std::string str() const { return std::to_string(index) + "/" + std::to_string(count); }
};

/// Parses "i/N" (0 <= i < N). @throws std::invalid_argument naming the text and the rule.
Shard parse_shard(const std::string& text);

/// A non-negative decimal integer (an environment variable's or --shard's), or throws
/// std::invalid_argument "<what> = '<text>'. Violated constraint: a non-negative integer".
int parse_count(const std::string& text, const std::string& what);

/// Reads an environment variable; empty optional when unset. Tests pass their own.
using EnvLookup = std::function<std::optional<std::string>(const std::string& name)>;
/// The process environment (std::getenv).
EnvLookup process_environment();

/// The shard from the launching engine's environment (order above), or 0/1.
/// @throws std::invalid_argument for a malformed or inconsistent variable, naming it.
Shard shard_from_environment(const EnvLookup& env);

/// `explicit_text` ("i/N", from --shard) when not empty, else shard_from_environment(env).
Shard resolve_shard(const std::string& explicit_text, const EnvLookup& env = process_environment());

}  // namespace vbc::app
