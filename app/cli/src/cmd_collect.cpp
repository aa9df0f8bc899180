// `vbc collect`: records the visual-servo expert's episodes as an episode dataset (scene video,
// with --wrist the wrist video too, frames.csv with the expert's phase as each frame's action
// label, episode.json), resumably.

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <set>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/io/calibration_io.hpp"
#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;

struct CollectOptions {
  std::string scenario = std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml";
  int episodes = 10;
  std::uint64_t seed = 0;
  fs::path out;
  std::string policy = "expert";
  std::string json;
  bool wrist = false;
};

// Seeds whose episodes are already complete in the dataset (an interrupted collection left
// only whole episodes: the writer renames a finished episode into place).
std::set<std::uint64_t> recorded_seeds(const fs::path& root) {
  std::set<std::uint64_t> seeds;
  const fs::path episodes = root / "episodes";
  if (!fs::is_directory(episodes)) return seeds;
  for (const auto& e : fs::directory_iterator(episodes)) {
    const fs::path info = e.path() / "episode.json";
    if (!fs::is_regular_file(info)) continue;
    seeds.insert(policy::read_episode_info(info).seed);
  }
  return seeds;
}

int run_collect(const CollectOptions& o) {
  const Scenario scenario = load_scenario(o.scenario);
  auto policy = make_policy(o.policy);
  const auto done = recorded_seeds(o.out);
  std::vector<std::uint64_t> todo;
  for (int k = 0; k < o.episodes; ++k) {
    if (!done.count(o.seed + static_cast<std::uint64_t>(k))) todo.push_back(o.seed + static_cast<std::uint64_t>(k));
  }
  if (todo.size() < static_cast<std::size_t>(o.episodes)) {
    spdlog::info("resuming: {} of {} episodes are already in {}", o.episodes - todo.size(), o.episodes, o.out.string());
  }
  RunOptions run;
  run.record_dir = o.out;
  run.record_wrist = o.wrist;
  EpisodeRunner runner(scenario, run);
  nlohmann::json detail = nlohmann::json::array();
  int successes = 0;
  {
    ProgressBar bar("collect", todo.size());
    for (const auto seed : todo) {
      const EpisodeResult r = runner.run(*policy, seed);
      successes += r.success ? 1 : 0;
      detail.push_back({{"seed", seed}, {"success", r.success}, {"duration_s", r.duration_s}});
      bar.advance(1, std::to_string(successes) + " ok");
    }
  }
  runner.finish();
  const nlohmann::json report = {{"dataset", o.out.string()}, {"scenario", scenario.name},
                                 {"policy", policy->name()}, {"first_seed", o.seed},
                                 {"episodes", o.episodes}, {"already_recorded", o.episodes - todo.size()},
                                 {"recorded", todo.size()}, {"successes", successes},
                                 {"episodes_detail", detail}};
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    std::cout << "collect: recorded " << todo.size() << " episodes (" << successes << " successful) into "
              << o.out.string() << "; " << (o.episodes - todo.size()) << " were already there\n";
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
  cmd->add_option("--out", o->out, "dataset folder (created, or resumed: recorded seeds are skipped)")->required();
  cmd->add_option("--policy", o->policy, "the demonstrator: expert (visual servo) or scripted (ground truth)")
      ->check(CLI::IsMember({"expert", "scripted"}))->capture_default_str();
  cmd->add_flag("--wrist", o->wrist, "also record the wrist camera (wrist.mp4 in each episode)");
  cmd->add_option("--json", o->json, "write a JSON report to FILE ('-' = stdout)");
  cmd->callback([o, &body] { body = [o] { return run_collect(*o); }; });
}

}  // namespace vbc::app
