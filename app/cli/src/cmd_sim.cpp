// vbc sim: headless simulation episodes of a scenario with a policy; success report.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/io/assets.hpp"
#include "vbc/app/io/calibration_io.hpp"
#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/evaluation.hpp"
#include "vbc/app/loop/evaluation_report.hpp"
#include "vbc/app/loop/mpi_gather.hpp"
#include "vbc/app/loop/expert_policy.hpp"
#include "vbc/app/loop/shard.hpp"

namespace vbc::app {

namespace {

struct SimOptions {
  std::string scenario = asset_path("scenarios/sort3.yaml");
  int episodes = 1;
  std::uint64_t seed = 0;
  std::string policy = "scripted";
  std::string record, video, json;
  std::string plots;  // expert: servo error PNGs
  int jobs = 0;       // 0: all cores (1 with --video)
  std::string shard;  // "i/N"; empty: from the environment, else the whole run
  bool profile = false;
  bool no_fallback = false;
  bool full_frame_detection = false;
  std::string faults;  // FaultSpec::parse
};

struct MergeOptions {
  std::vector<std::string> reports;
  std::string json = "-";
};

void print_summary(const nlohmann::json& report, std::ostream& out) {
  out << "sim: " << report["successes"].get<int>() << "/" << report["episodes"].get<int>()
      << " episodes succeeded (" << report["success_rate"].get<double>() * 100 << " %), "
      << report["sim_time_s"].get<double>() << " s simulated in "
      << report["timing"].value("wall_time_s", 0.0) << " s\n";
  if (report["timing"].contains("profile")) {
    const nlohmann::json& p = report["timing"]["profile"];
    out << "profile: CPU seconds per simulated second (" << p["sim_time_s"].get<double>() << " s simulated)\n";
    for (auto it = p["stages"].begin(); it != p["stages"].end(); ++it) {
      const std::string& name = it.key();
      const int depth = int(std::count(name.begin(), name.end(), '/'));
      char line[160];
      std::snprintf(line, sizeof line, "  %-*s%-*s %8.4f  (%ld calls)\n", 2 * depth, "", 40 - 2 * depth,
                    name.substr(name.rfind('/') + 1).c_str(), it.value()["cpu_s_per_sim_s"].get<double>(),
                    it.value()["calls"].get<long>());
      out << line;
    }
  }
  if (report.contains("grasp_alignment")) {
    out << grasp_alignment_summary(grasps_from_json(report["grasp_alignment"]["grasps"])) << '\n';
  }
}

int run_sim(const SimOptions& o) {
  const Shard shard = resolve_shard(o.shard);
  EvaluationSpec spec;
  spec.scenario = o.scenario;
  spec.policy = o.policy;
  for (int k = 0; k < o.episodes; ++k) {
    if (shard.owns(std::size_t(k))) spec.seeds.push_back(o.seed + std::uint64_t(k));
  }
  if (spec.seeds.empty() && shard.source != "mpi") {  // an MPI rank still joins the gather
    throw std::invalid_argument("--shard " + shard.str() + " of " + std::to_string(o.episodes) +
                                " episodes holds no episode");
  }
  spec.run.record_dir = o.record;
  spec.run.video = o.video;
  spec.run.profile = o.profile;
  spec.run.faults = FaultSpec::parse(o.faults);
  spec.policy_options.no_fallback = o.no_fallback;
  spec.policy_options.full_frame_detection = o.full_frame_detection;
  spec.plots = o.plots;
  spec.jobs = o.jobs > 0 ? o.jobs : (o.video.empty() ? default_jobs(shard) : 1);
  if (!shard.whole()) spdlog::info("sim: shard {} ({}): {} of {} episodes", shard.str(), shard.source, spec.seeds.size(), o.episodes);
  if (spec.jobs > 1) spdlog::info("sim: {} worker processes", spec.jobs);
  const EvaluationResult run = run_evaluation(spec, terminal_progress());
  nlohmann::json timing = {{"wall_time_s", run.wall_time_s}, {"jobs", spec.jobs}, {"episodes", run.timings}};
  if (!shard.whole()) timing["shard"] = shard.str();
  nlohmann::json report = build_report(run.meta, run.records, timing);
  if (shard.source == "mpi") {
    // Under mpirun: rank 0 gathers every rank's part and writes the merged report alone.
    const auto parts = mpi_gather_at_root(report.dump());
    if (!parts) return kExitOk;
    std::vector<nlohmann::json> reports;
    std::vector<std::string> names;
    for (std::size_t r = 0; r < parts->size(); ++r) {
      reports.push_back(nlohmann::json::parse((*parts)[r]));
      names.push_back("rank " + std::to_string(r));
    }
    report = merge_reports(reports, names);
  }
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") print_summary(report, std::cout);
  return report["successes"] == report["episodes"] ? kExitOk : kExitTaskFailed;
}

int run_merge(const MergeOptions& o) {
  std::vector<nlohmann::json> reports;
  for (const std::string& path : o.reports) {
    std::ifstream in(path);
    if (!in) throw std::invalid_argument("merge: cannot read '" + path + "'");
    try {
      reports.push_back(nlohmann::json::parse(in));
    } catch (const nlohmann::json::parse_error& e) {
      throw std::invalid_argument("merge: '" + path + "' is not JSON: " + e.what());
    }
  }
  const nlohmann::json merged = merge_reports(reports, o.reports);
  write_json_report(merged, o.json);
  if (o.json != "-") print_summary(merged, std::cout);
  return merged["successes"] == merged["episodes"] ? kExitOk : kExitTaskFailed;
}

}  // namespace

void add_sim_command(CLI::App& root, CommandBody& body) {
  auto opts = std::make_shared<SimOptions>();
  CLI::App* cmd = root.add_subcommand(
      "sim", "Headless simulation episodes of a scenario with a policy; success report");
  cmd->add_option("--scenario", opts->scenario, "scenario YAML file")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--episodes", opts->episodes, "number of episodes (seeds S, S+1, ...)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", opts->seed, "seed of the first episode")->capture_default_str();
  cmd->add_option("--policy", opts->policy,
                  "scripted (ground-truth expert), expert (visual servo on the wrist camera) or "
                  "MODEL_DIR (the learned policy: a model directory of vbc train, e.g. "
                  "assets/models/default)")
      ->capture_default_str();
  cmd->add_option("--record", opts->record, "write the episodes as an episode dataset here");
  cmd->add_option("--video", opts->video, "write the scene camera of all episodes to this mp4");
  cmd->add_option("--json", opts->json, "write the JSON report to FILE ('-' = stdout)");
  cmd->add_option("--plots", opts->plots, "expert: servo error curves, one PNG per episode, here");
  cmd->add_option("--jobs,-j", opts->jobs,
                  "worker processes running episodes in parallel (default: all cores; 1 with --video); "
                  "the report is the same for any number")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--no-fallback", opts->no_fallback,
               "learned policy: no fallback of the skill's completion after 0.5 s; only the CNN moves "
               "the phase on (the report's learned.fallback_enabled is false)");
  cmd->add_flag("--full-frame-detection", opts->full_frame_detection,
               "expert and learned policy: search each camera frame whole for tags, instead of the "
               "windows around the tags last seen with a periodic full search (slower; to compare)");
  cmd->add_option("--faults", opts->faults,
                  "inject faults, drawn from each episode's seed: comma-separated NAME=LEVEL of drop "
                  "(probability a camera frame is lost), blur (motion blur length, px), noise (extra "
                  "pixel noise sigma), occlusion (bursts per s covering one tag, occlusion_s long, "
                  "default 1 s), latency (frames), encoder (joint noise sigma, rad), slip (grasp "
                  "breaks, probability per s held), drift (scene camera pose drift by the time limit, "
                  "m and rad); e.g. drop=0.1,encoder=0.002")
      ->capture_default_str();
  cmd->add_flag("--profile", opts->profile,
               "time every stage of the loop (physics, rendering per camera, the policy's tag "
               "detection, CNN and servo, recording): a table of CPU seconds per simulated second, "
               "and \"timing\".\"profile\" in the JSON report");
  cmd->add_option("--shard", opts->shard,
                  "run only shard i of N (episodes k with k % N == i), e.g. 0/4; default from "
                  "SLURM_ARRAY_TASK_ID/_COUNT, JOB_COMPLETION_INDEX with VBC_SHARD_COUNT, "
                  "OMPI_COMM_WORLD_RANK/_SIZE or SLURM_PROCID/SLURM_NTASKS (under mpirun rank 0 gathers the ranks' parts and writes "
                  "the merged report); merge other shards' reports with `vbc sim merge`");
  cmd->footer("Exit code 0 when every episode succeeded, 3 when some failed, 1 on bad input.\n"
              "Everything in the JSON report except \"timing\" depends only on the scenario, seeds, "
              "policy and model: it is identical for any --jobs and --shard split.");
  cmd->callback([opts, cmd, &body] {
    if (cmd->got_subcommand("merge")) return;
    body = [opts] { return run_sim(*opts); };
  });

  auto merge = std::make_shared<MergeOptions>();
  CLI::App* m = cmd->add_subcommand(
      "merge", "Merge the JSON reports of shards (or any parts) of one evaluation into one report");
  m->add_option("reports", merge->reports, "the parts' JSON reports")->required()->check(CLI::ExistingFile);
  m->add_option("--json", merge->json, "write the merged report to FILE ('-' = stdout)")->capture_default_str();
  m->footer("The merged report is the one a single process would have written for all the parts' "
            "episodes (except \"timing\").");
  m->callback([merge, &body] { body = [merge] { return run_merge(*merge); }; });
}

}  // namespace vbc::app
