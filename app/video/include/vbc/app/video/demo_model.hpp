#pragma once
/// @file
/// The policy model of `vbc run`: a model directory given explicitly must load and fit the
/// scenario (heads "object" and "action", action classes the skill's phases, object classes
/// covering the matched objects' classes); the bundled default may be absent, and then the
/// run goes on without a model and says so.

#include <filesystem>
#include <optional>
#include <string>

#include "vbc/app/video/demo_scene.hpp"
#include "vbc/policy/policy_model.hpp"

namespace vbc::app {

/// @param[in] dir    the model directory; empty: assets/models/default
/// @param[in] given  the user named it (then a missing model is an error)
/// @param[out] note  "model DIR", or why none is used
/// @throws std::runtime_error for an unreadable model, std::invalid_argument for one whose
/// heads or classes do not fit the scenario (naming both class lists).
std::optional<policy::PolicyModel> load_demo_model(const std::filesystem::path& dir, bool given,
                                                   const Scenario& scenario, const SceneMatch& match,
                                                   std::string* note);

}  // namespace vbc::app
