#pragma once
/// @file
/// One episode's scene, drawn from the scenario's randomisation with the episode seed: the
/// same (scenario, seed) always gives the same scene, whatever ran before it.

#include <cstdint>
#include <vector>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/sim/renderer.hpp"
#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

/// What an episode is played in.
struct EpisodeScene {
  sim::SimConfig cell;      ///< objects (and distractors) placed, coloured, tagged
  sim::RenderConfig render;  ///< lighting, texture noise
  /// The scenario's cameras with the fixed ones where they really are this episode (camera
  /// randomisation); policies without ground truth are told the scenario's nominal poses.
  std::vector<ScenarioCamera> cameras;
};

/// Draws the scene of episode `seed`. Scenarios without a family (randomisation.objects,
/// colors, distractors, bin and camera keys) draw exactly what they drew before those keys
/// existed: the family's draws use their own random stream.
/// @throws std::runtime_error if no non-overlapping placement is found in 1000 draws.
EpisodeScene sample_scene(const Scenario& scenario, std::uint64_t seed);

/// sample_scene(scenario, seed).cell, with its render settings in `render` when given.
sim::SimConfig sample_episode(const Scenario& scenario, std::uint64_t seed,
                              sim::RenderConfig* render = nullptr);

/// HSV (hue in degrees, saturation and value in [0, 1]) to linear RGB in [0, 1].
sim::Rgb hsv_to_rgb(double hue_deg, double saturation, double value);

}  // namespace vbc::app
