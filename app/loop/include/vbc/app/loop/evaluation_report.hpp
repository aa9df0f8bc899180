#pragma once
/// @file
/// The report of an evaluation (`vbc sim --json`) as a function of its episode records alone,
/// so that a run in one process, in parallel worker processes or in shards on many machines
/// gives the same report: records are sorted by seed, and every figure of the summary is
/// computed from them in that order.
///
/// Everything in the report except the "timing" object (wall times, jobs, shards) depends only
/// on (scenario, seeds, policy, model): it is bit-identical however the episodes were spread.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/expert_policy.hpp"

namespace vbc::app {

/// What every part of one evaluation shares: the scenario and policy it evaluates.
struct ReportMeta {
  std::string scenario;               ///< Scenario::name
  std::string policy;                 ///< Policy::name()
  std::vector<std::string> uses;      ///< Policy::uses()
  nlohmann::json policy_config = nlohmann::json::object();  ///< Policy::report_config()
  nlohmann::json faults;  ///< FaultSpec::to_json() of the injected faults; null: none
};

ReportMeta report_meta(const Scenario& scenario, const Policy& policy, const FaultSpec& faults = {});
nlohmann::json meta_json(const ReportMeta& meta);
ReportMeta meta_from_json(const nlohmann::json& j);

/// One episode's record (no wall time: see episode_timing).
nlohmann::json episode_record(const EpisodeResult& r);
/// One episode's wall time and the process's memory and files at its end, {"seed",
/// "wall_time_s", "resident_mib", "open_files"} (and its "profile" when profiled), for the
/// report's timing.
nlohmann::json episode_timing(const EpisodeResult& r);

/// The stage profiles of episode_timing entries summed, with each stage's CPU seconds per
/// simulated second: {"sim_time_s", "stages": {name: {cpu_s, wall_s, calls, cpu_s_per_sim_s}}};
/// null when no entry has a profile.
nlohmann::json profile_summary(const nlohmann::json& episode_timings, double sim_time_s);

/// Sorts records (or timing entries) by their "seed", keeping equal seeds in order.
void sort_by_seed(std::vector<nlohmann::json>& entries);

/// Adds `b` into `a`: numbers add, arrays concatenate, objects recurse; other values of `b`
/// replace those of `a`.
void add_stats(nlohmann::json& a, const nlohmann::json& b);

/// The report: counts, success rate, simulated time, the policies' summed episode stats (the
/// expert's grasps become "grasp_alignment"), "episodes_detail" sorted by seed, and "timing".
/// @throws std::invalid_argument when two records have the same seed.
nlohmann::json build_report(const ReportMeta& meta, std::vector<nlohmann::json> records,
                            const nlohmann::json& timing);

/// One report from the reports of parts of one evaluation (shards, workers): the same report
/// as if one process had run all their episodes; "timing" holds the longest part's wall time.
/// @throws std::invalid_argument for no report, parts of different scenarios or policies, a
/// seed in two parts, or a file that is not a vbc sim report (`where` names each part).
nlohmann::json merge_reports(const std::vector<nlohmann::json>& reports,
                             const std::vector<std::string>& where);

/// The grasps of grasp_alignment_report(...)["grasps"], read back.
std::vector<GraspAlignment> grasps_from_json(const nlohmann::json& grasps);

/// The report without its "timing": what must be identical between two runs of one evaluation.
nlohmann::json without_timing(nlohmann::json report);

}  // namespace vbc::app
