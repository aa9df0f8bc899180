#pragma once
/// @file
/// Runs many seeded episodes of one scenario and policy, in this process or spread over
/// worker processes (`--jobs N`), and returns their records for evaluation_report.hpp.
///
/// Workers are forked before anything heavy is loaded (no EGL context, no model, no thread
/// pool exists yet), each builds its own world, renderer and policy, and runs the seeds
/// k, k + N, k + 2N, ... of the list it is given. It sends one JSON line per finished episode
/// through a pipe; the parent gathers them. An episode's result depends only on its scenario,
/// seed and policy, so the records are the same for any number of workers.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/evaluation_report.hpp"
#include "vbc/app/loop/progress.hpp"
#include "vbc/app/loop/shard.hpp"

namespace vbc::app {

struct EvaluationSpec {
  std::string scenario;                ///< scenario YAML file
  std::string policy = "scripted";     ///< make_policy name: scripted, expert or a model folder
  PolicyOptions policy_options;        ///< make_policy options
  std::vector<std::uint64_t> seeds;    ///< the episodes to run, in this order
  /// With RunOptions::record_dir: episode seeds[i] is recorded as episodes/<first_index + i>
  /// (unset: policy::next_episode_index of the dataset at the start).
  std::optional<int> first_index;
  RunOptions run;                      ///< recording; a single video needs jobs == 1
  std::filesystem::path plots;         ///< expert: one servo-error PNG per episode here
  int jobs = 1;                        ///< worker processes (1: in this process)
};

struct EvaluationResult {
  ReportMeta meta;
  std::vector<nlohmann::json> records;  ///< episode_record of each episode, in seed order
  std::vector<nlohmann::json> timings;  ///< episode_timing of each episode, in seed order
  double wall_time_s = 0;
};

/// The number of processor cores this process may use (at least 1).
int available_cores();

/// --jobs when the user gives none: all cores, but one process for an mpirun rank (mpirun
/// already starts one rank per slot).
int default_jobs(const Shard& shard);

/// Runs the episodes. `progress` advances once per finished episode with "k/n ok".
/// @throws std::invalid_argument for jobs < 1 or a video with jobs > 1; std::runtime_error
/// when a worker fails (its message) or dies.
EvaluationResult run_evaluation(const EvaluationSpec& spec, const ProgressFactory& progress = {});

}  // namespace vbc::app
