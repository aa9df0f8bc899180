// `vbc collect`: records the visual-servo expert's episodes as an episode dataset (scene video,
// with --wrist the wrist video too, frames.csv with the expert's phase as each frame's action
// label, episode.json), resumably.

#include <cstdint>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/io/assets.hpp"
#include "vbc/app/io/calibration_io.hpp"
#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/evaluation.hpp"
#include "vbc/app/loop/recorded_results.hpp"
#include "vbc/app/loop/shard.hpp"
#include "vbc/policy/dataset.hpp"
#include "vbc/policy/dataset_merge.hpp"
#include "vbc/policy/verify_dataset.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;

struct CollectOptions {
  std::string scenario = asset_path("scenarios/sort3.yaml");
  int episodes = 10;
  std::uint64_t seed = 0;
  fs::path out;
  std::string policy = "expert";
  std::string json;
  std::string shard;  // "i/N"; empty: from the environment
  bool wrist = false;
  std::string window = "tag";  // the frames' window: tag (object_window) or table (table_window)
  int jobs = 0;  // 0: all cores
  // The expert's hold at each goal; the default gives the learned policy's CNN the frames it
  // sees while its skill waits at a goal (ExpertConfig::goal_dwell_s).
  double goal_dwell_s = 0.5;
  bool goal_dwell_given = false;
};

int run_collect(const CollectOptions& o) {
  const Scenario scenario = load_scenario(o.scenario);
  // Seeds already complete in the dataset: an interrupted collection leaves only whole episodes.
  const auto done = recorded_episodes(o.out);
  std::vector<std::uint64_t> todo;
  const Shard shard = resolve_shard(o.shard);
  if (!shard.whole()) spdlog::info("collect: shard {} ({})", shard.str(), shard.source);
  std::size_t owned = 0;  // episodes of this shard
  for (int k = 0; k < o.episodes; ++k) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(k);
    if (!shard.owns(std::size_t(k))) continue;
    ++owned;
    if (!done.count(seed)) todo.push_back(seed);
  }
  if (todo.size() < owned) {
    spdlog::info("resuming: {} of {} episodes are already in {}", owned - todo.size(), owned, o.out.string());
  }
  EvaluationSpec spec;
  spec.scenario = o.scenario;
  spec.policy = o.policy;
  if (o.policy == "expert") {
    spec.policy_options.goal_dwell_s = o.goal_dwell_s;
  } else if (o.goal_dwell_given) {
    throw std::invalid_argument("--goal-dwell applies to the expert demonstrator, not to --policy " + o.policy);
  }
  spec.seeds = todo;
  spec.run.record_dir = o.out;
  spec.run.record_wrist = o.wrist;
  spec.run.record_roi = o.window == "table" ? "table_window" : "object_window";
  spec.jobs = o.jobs > 0 ? o.jobs : default_jobs(shard);
  if (spec.jobs > 1 && todo.size() > 1) spdlog::info("collect: {} worker processes", spec.jobs);
  const EvaluationResult run = todo.empty() ? EvaluationResult{} : run_evaluation(spec, terminal_progress());
  if (todo.empty()) policy::remove_interrupted_writes(o.out);  // what a killed run left
  nlohmann::json detail = nlohmann::json::array();
  int successes = 0;
  for (const nlohmann::json& r : run.records) {
    successes += r["success"].get<bool>() ? 1 : 0;
    detail.push_back({{"seed", r["seed"]}, {"success", r["success"]}, {"duration_s", r["duration_s"]}});
  }
  const nlohmann::json report = {{"dataset", o.out.string()}, {"scenario", scenario.name},
                                 {"policy", o.policy}, {"first_seed", o.seed},
                                 {"episodes", owned}, {"already_recorded", owned - todo.size()},
                                 {"recorded", todo.size()}, {"successes", successes},
                                 {"episodes_detail", detail}};
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    std::cout << "collect: recorded " << todo.size() << " episodes (" << successes << " successful) into "
              << o.out.string() << "; " << (owned - todo.size()) << " were already there\n";
  }
  return kExitOk;
}

}  // namespace

void add_collect_command(CLI::App& root, CommandBody& body) {
  auto o = std::make_shared<CollectOptions>();
  auto* cmd = root.add_subcommand("collect", "Record expert demonstrations into an episode dataset");
  cmd->add_option("--scenario", o->scenario, "scenario YAML file")->check(CLI::ExistingFile)->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "episodes to have in the dataset (seeds S, S+1, ...)")
      ->check(CLI::Range(1, 1000000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the first episode")->capture_default_str();
  // Required unless `collect merge` is given (CLI11 would demand a required option of the
  // parent for its subcommand too): checked in the callback.
  cmd->add_option("--out", o->out, "dataset folder (created, or resumed: recorded seeds are skipped); required");
  cmd->add_option("--policy", o->policy, "the demonstrator: expert (visual servo) or scripted (ground truth)")
      ->check(CLI::IsMember({"expert", "scripted"}))->capture_default_str();
  cmd->add_option("--goal-dwell", o->goal_dwell_s,
                  "expert: seconds to hold at each phase's goal before the next phase, those frames "
                  "labelled with the next phase (what the learned policy's CNN sees while its skill "
                  "waits at a goal); 0: move on at once")
      ->check(CLI::Range(0.0, 10.0))->capture_default_str()
      ->each([o](const std::string&) { o->goal_dwell_given = true; });
  cmd->add_flag("--wrist", o->wrist, "also record the wrist camera (wrist.mp4 in each episode)");
  cmd->add_option("--window", o->window,
                  "the window frames.csv's roi_* frame around the target: tag (moves with its tag, "
                  "11 cm over it) or table (stands on the table under it, 34 cm tall: the lift and "
                  "the approaching gripper show; models trained on it stretch it to their input)")
      ->check(CLI::IsMember({"tag", "table"}))->capture_default_str();
  cmd->add_option("--json", o->json, "write a JSON report to FILE ('-' = stdout)");
  cmd->add_option("--jobs,-j", o->jobs,
                  "worker processes recording episodes in parallel (default: all cores); episode "
                  "folders are numbered in seed order, as with --jobs 1")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--shard", o->shard,
                  "record only shard i of N (episodes k with k % N == i), e.g. 0/4; default from the "
                  "Slurm, Kubernetes or MPI environment; give each shard its own --out and join them with "
                  "`vbc collect merge`");
  cmd->callback([o, cmd, &body] {
    if (cmd->got_subcommand("merge")) return;
    if (o->out.empty()) throw CLI::RequiredError("--out");
    body = [o] { return run_collect(*o); };
  });

  auto parts = std::make_shared<std::vector<fs::path>>();
  auto merged = std::make_shared<fs::path>();
  auto* m = cmd->add_subcommand(
      "merge", "Merge the datasets of shards (or any parts) of one collection into one dataset");
  m->add_option("datasets", *parts, "the parts' dataset folders")->required()->check(CLI::ExistingDirectory);
  m->add_option("--out", *merged, "the merged dataset (a new folder)")->required();
  m->footer("Episodes are renumbered in seed order: the dataset one process collecting every seed writes.");
  m->callback([parts, merged, &body] {
    body = [parts, merged] {
      const std::size_t n = policy::merge_datasets(*parts, *merged);
      std::cout << "collect merge: " << n << " episodes from " << parts->size() << " datasets into "
                << merged->string() << "\n";
      return int(kExitOk);
    };
  });
}

}  // namespace vbc::app
