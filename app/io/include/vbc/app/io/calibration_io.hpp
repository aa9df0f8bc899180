#pragma once
/// @file
/// Inputs and outputs shared by the `vbc calibrate` subcommands: image lists, poses in YAML and
/// JSON, and the report of a calibration.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <yaml-cpp/yaml.h>

namespace vbc::app {

/// The image files named by `inputs` (files, or folders expanded to their .png/.jpg/.pgm/.ppm/
/// .bmp/.tif files sorted by name). @throws std::invalid_argument for a missing path or an
/// empty folder.
std::vector<std::filesystem::path> expand_image_inputs(const std::vector<std::string>& inputs);

/// Reads an 8-bit grey image. @throws std::invalid_argument naming the file if unreadable or empty.
vpImage<unsigned char> read_grey_image(const std::filesystem::path& path);

/// A pose as {t: [x, y, z], tu: [tux, tuy, tuz]} (metres, theta-u radians) plus its 4x4 matrix.
nlohmann::json pose_json(const vpHomogeneousMatrix& a_M_b);

/// Writes `report` as JSON to `target` ("-" for stdout), atomically for a file.
void write_json_report(const nlohmann::json& report, const std::string& target);

/// Writes a YAML document atomically.
void write_yaml_file(const YAML::Emitter& out, const std::filesystem::path& path);

}  // namespace vbc::app
