#pragma once
/// @file
/// How a learned model's classes meet a scenario, checked once before an episode: each object
/// class of the model goes to the first bin that accepts it and is grasped as the scenario's
/// first object of that class (its shape and size: class data, as a catalogue would give), and
/// the action classes must be the skill's phases in order.

#include <string>
#include <vector>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/policy/model_info.hpp"
#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

/// The model's object classes with their bin and their grasp geometry.
struct ClassBins {
  std::vector<std::string> classes;         ///< the model's object classes, in its order
  std::vector<int> bin;                     ///< per class: index into scenario.sim.bins
  std::vector<sim::ObjectConfig> geometry;  ///< per class: shape and size of its prototype
  int action_head = -1, object_head = -1;   ///< indices of the heads in the model's outputs
};

/// Matches `model` (read from `model_dir`, named in messages) against `scenario`.
/// @throws std::invalid_argument "model 'DIR' does not fit scenario 'FILE': ..." when the model
/// lacks the object or action head, its action classes are not the phases approach ... retreat
/// in order, one of its object classes is accepted by no bin or has no object in the scenario
/// to take its shape from, or an object of the scenario has a class the model does not know.
ClassBins match_classes(const policy::ModelInfo& model, const std::string& model_dir,
                        const Scenario& scenario);

}  // namespace vbc::app
