#pragma once
/// @file
/// What a scenario implies for videos rendered from it: the scene registry (each object's and
/// bin's tag with its mount, the table's reference tag as the world) and the camera file of
/// its scene camera. `vbc run --export-inputs` writes them next to a recorded demonstration
/// (scripts/make-demo.sh); a real cell would have them from `vbc calibrate`.

#include "vbc/app/io/camera_file.hpp"
#include "vbc/app/io/scenario_file.hpp"
#include "vbc/perception/scene_registry.hpp"

namespace vbc::app {

/// Objects (name, class, tag on the top face: t_M_o puts the object frame at its centre),
/// bins (name, accepted classes separated by commas, tag on the table beside the +x wall:
/// t_M_o puts the bin frame at its centre) and the world tag (t_M_w), as sim::World builds
/// them. @throws std::invalid_argument for an unknown tag family.
perception::SceneRegistry registry_from_scenario(const sim::SimConfig& cell);

/// The intrinsics and image size of the scenario's first fixed camera.
/// @throws std::invalid_argument if it has none.
CameraFile scene_camera_file(const Scenario& scenario);

}  // namespace vbc::app
