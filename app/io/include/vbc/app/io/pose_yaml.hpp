#pragma once
/// @file
/// Poses in the YAML files users write (registries, calibration outputs and inputs): one
/// reader and one writer for all of them.

#include <string>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <yaml-cpp/yaml.h>

namespace vbc::app {

/// Reads a pose {t: [x, y, z], tu: [tux, tuy, tuz]} (metres, theta-u radians; a missing t or
/// tu is zero) or {matrix: [4 rows of 4]} (a rigid transform).
/// @throws std::invalid_argument "<where>.<field>: <what is wrong>" on a malformed pose.
vpHomogeneousMatrix parse_pose_yaml(const YAML::Node& node, const std::string& where);

/// Writes {t, tu} as a flow map (the form parse_pose_yaml reads), without "-0".
void emit_pose_yaml(YAML::Emitter& out, const vpHomogeneousMatrix& a_M_b);

}  // namespace vbc::app
