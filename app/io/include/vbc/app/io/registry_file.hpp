#pragma once
/// @file
/// The scene registry YAML: which tags sit on which objects and bins, and the world reference.
///
/// ```yaml
/// world:                       # optional
///   tag: {family: 36h11, id: 0, size: 0.08}
///   t_M_w: {t: [0, 0, 0], tu: [0, 0, 0]}   # optional: the world frame in that tag's frame
/// objects:
///   - name: red_cube
///     class: cube              # optional
///     tags:
///       - {family: 36h11, id: 1, size: 0.04, t_M_o: {t: [0, 0, -0.02], tu: [0, 0, 0]}}
/// bins:
///   - name: left_bin
///     accepts: cube            # optional
///     tags:
///       - {id: 10, size: 0.06} # family defaults to 36h11, t_M_o to identity
/// ```
/// Sizes are black-square edges in metres; `t` in metres, `tu` (theta-u) in radians.

#include <filesystem>

#include "vbc/perception/scene_registry.hpp"

namespace vbc::app {

/// Reads and validates a registry file. Unknown keys are errors.
/// @throws std::invalid_argument naming the file, the YAML path of the bad entry
///         (e.g. "objects[0].tags[1].size") and the rule it breaks, or a tag named twice.
perception::SceneRegistry load_registry_file(const std::filesystem::path& path);

/// Writes a registry in the format above, atomically (load_registry_file reads it back equal).
/// @throws std::runtime_error if the file cannot be written.
void save_registry_file(const std::filesystem::path& path, const perception::SceneRegistry& registry);

}  // namespace vbc::app
