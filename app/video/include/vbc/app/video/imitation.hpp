#pragma once
/// @file
/// Executes a demonstrated task in simulation: the visual-servo expert (ExpertPolicy) follows
/// the steps as an explicit plan (ExpertConfig::plan), closed-loop on the wrist camera's
/// rendered images, in a scenario built from the demonstration (execution_scenario). Each
/// step succeeds when its object ends at rest inside the bin the demonstration put it in.

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/expert_policy.hpp"
#include "vbc/app/loop/progress.hpp"
#include "vbc/app/video/task_extraction.hpp"

namespace vbc::app {

struct ImitationOptions {
  ExpertConfig expert;                 ///< its plan is replaced by the steps
  std::filesystem::path rollout_video; ///< scene camera during the execution (mp4), optional
  int rollout_every = 1;               ///< ... every this many control ticks (>= 1)
  std::filesystem::path wrist_video;   ///< wrist camera during the execution (mp4), optional
  std::filesystem::path servo_plot;    ///< the expert's servo error curves (PNG), optional
  ProgressFactory progress;            ///< reports the ticks executed ("execute"), optional
};

/// How one step went in simulation. Times are simulated seconds from the start, -1 if never.
struct StepOutcome {
  std::string object, bin;
  bool success = false;
  std::string ended_in;    ///< the bin the object rests in at the end, empty if none
  double started_s = -1;   ///< first tick the expert worked on it
  double grasped_s = -1;   ///< first tick of lifting it
  double released_s = -1;  ///< first tick of releasing it
  double finished_s = -1;  ///< last tick the expert worked on it
};

struct ImitationResult {
  EpisodeResult episode;
  std::vector<StepOutcome> steps;  ///< in the order of the plan
};

/// Runs one episode. @throws std::invalid_argument for a step naming an object or bin the
/// scenario lacks; std::runtime_error if the simulation or an output fails.
ImitationResult imitate(const Scenario& scenario, const std::vector<DemoStep>& steps,
                        const ImitationOptions& options);

}  // namespace vbc::app
