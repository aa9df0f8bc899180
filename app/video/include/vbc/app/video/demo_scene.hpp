#pragma once
/// @file
/// The link between a demonstration's scene registry and the scenario that executes it: each
/// registry object and bin is matched to the scenario's by tag (family and id); the scenario
/// gives geometry (shape, size, mass, bin walls, arm, cameras), the video gives poses.

#include <optional>
#include <string>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/perception/scene_registry.hpp"

namespace vbc::app {

/// Registry items matched to the scenario.
struct SceneMatch {
  struct Item {
    std::size_t registry = 0;  ///< index into SceneRegistry::items
    std::size_t scenario = 0;  ///< index into SimConfig::objects (or ::bins)
  };
  std::vector<Item> objects, bins;  ///< in registry order
};

/// Matches by tag. @throws std::invalid_argument naming the registry file and the item when
/// an item's tags match no scenario object (or bin) or several, when two items match the
/// same one, or when the registry has no object or no bin: the registry disagrees with the
/// scenario.
SceneMatch match_scene(const perception::SceneRegistry& registry, const Scenario& scenario,
                       const std::string& registry_name);

/// Where the video puts the matched items at the start (world frame).
struct ObservedScene {
  /// Pose of each SceneMatch::objects entry; absent (nullopt) when never seen.
  std::vector<std::optional<vpHomogeneousMatrix>> objects;
  std::vector<std::optional<vpHomogeneousMatrix>> bins;
};

/// The scenario to execute the demonstration in: only the matched objects, each resting at
/// the observed (x, y, yaw) (objects never seen are left out), bins at their observed pose
/// (else the scenario's), no randomisation (positions, colours, lighting, ids, texture, noise).
/// @throws std::invalid_argument when the observed poses overlap or leave the table
/// (SimConfig::validate), naming the objects.
Scenario execution_scenario(const Scenario& scenario, const SceneMatch& match,
                            const ObservedScene& observed);

}  // namespace vbc::app
