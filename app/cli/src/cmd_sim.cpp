// vbc sim: headless simulation episodes of a scenario with a policy; success report.

#include <cstdint>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/expert_policy.hpp"
#include "vbc/app/loop/learned_policy.hpp"
#include "vbc/common/atomic_file.hpp"

namespace vbc::app {

namespace {

struct SimOptions {
  std::string scenario = std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml";
  int episodes = 1;
  std::uint64_t seed = 0;
  std::string policy = "scripted";
  std::string record, video, json;
  std::string plots;  // expert: servo error PNGs
};

nlohmann::json to_json(const EpisodeResult& r) {
  nlohmann::json placed = nlohmann::json::array();
  for (const Placement& p : r.placed) {
    placed.push_back({{"object", p.object},
                      {"class", p.class_name},
                      {"bin", p.bin.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.bin)},
                      {"correct", p.correct},
                      {"error_m", p.error_m}});
  }
  nlohmann::json j = {{"seed", r.seed},         {"success", r.success},     {"duration_s", r.duration_s},
                      {"timed_out", r.timed_out}, {"arm_clear", r.arm_clear}, {"placed", placed},
                      {"wall_time_s", r.wall_time_s}, {"integrator_steps", r.integrator_steps},
                      {"stalled", r.stalled}};
  if (r.stalled) j["stall"] = r.stall;
  return j;
}

int run_sim(const SimOptions& o) {
  Scenario scenario = load_scenario(o.scenario);
  std::unique_ptr<Policy> policy = make_policy(o.policy);
  auto* expert = dynamic_cast<ExpertPolicy*>(policy.get());
  const auto* learned = dynamic_cast<const LearnedPolicy*>(policy.get());
  if (expert != nullptr && !o.plots.empty()) expert->set_plot_dir(o.plots);
  RunOptions run;
  run.record_dir = o.record;
  run.video = o.video;
  EpisodeRunner runner(scenario, run);
  nlohmann::json detail = nlohmann::json::array();
  int successes = 0;
  double sim_time = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  {
    ProgressBar bar("sim", std::size_t(o.episodes));
    for (int k = 0; k < o.episodes; ++k) {
      const std::uint64_t seed = o.seed + std::uint64_t(k);
      const EpisodeResult r = runner.run(*policy, seed);
      successes += r.success ? 1 : 0;
      sim_time += r.sim_time_s;
      detail.push_back(to_json(r));
      spdlog::debug("episode seed {}: {} in {:.1f} s sim, {:.1f} s wall, {} integrator steps",
                    seed, r.success ? "success" : "failure", r.duration_s, r.wall_time_s,
                    r.integrator_steps);
      if (r.stalled) spdlog::warn("episode seed {}: {}", seed, r.stall);
      bar.advance(1, std::to_string(successes) + "/" + std::to_string(k + 1) + " ok");
    }
  }
  runner.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double rate = o.episodes ? double(successes) / o.episodes : 0.0;
  nlohmann::json report = {{"episodes", o.episodes},   {"successes", successes},
                           {"success_rate", rate},     {"sim_time_s", sim_time},
                           {"wall_time_s", wall},      {"scenario", scenario.name},
                           {"policy", policy->name()}, {"uses", policy->uses()},
                           {"episodes_detail", detail}};
  if (learned != nullptr) report["learned"] = learned->stats();
  if (expert != nullptr) {
    expert->flush_plot();
    report["grasp_alignment"] = grasp_alignment_report(expert->grasp_alignments());
  }
  if (o.json == "-") {
    std::cout << report.dump(2) << '\n';
  } else if (!o.json.empty()) {
    common::AtomicFile out(o.json);
    out.stream() << report.dump(2) << '\n';
    out.commit();
  }
  if (o.json != "-") {
    std::cout << "sim: " << successes << "/" << o.episodes << " episodes succeeded ("
              << rate * 100 << " %), " << sim_time << " s simulated in " << wall << " s\n";
    if (expert != nullptr) std::cout << grasp_alignment_summary(expert->grasp_alignments()) << '\n';
  }
  return successes == o.episodes ? kExitOk : kExitTaskFailed;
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
  cmd->footer("Exit code 0 when every episode succeeded, 3 when some failed, 1 on bad input.");
  cmd->callback([opts, &body] { body = [opts] { return run_sim(*opts); }; });
}

}  // namespace vbc::app
