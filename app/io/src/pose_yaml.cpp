#include "vbc/app/io/pose_yaml.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <visp3/core/vpPoseVector.h>

namespace vbc::app {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

std::vector<double> numbers(const YAML::Node& node, std::size_t count, const std::string& where) {
  if (!node.IsSequence() || node.size() != count) {
    fail(where, "expected " + std::to_string(count) + " numbers");
  }
  std::vector<double> v;
  for (std::size_t i = 0; i < count; ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    try {
      v.push_back(node[i].as<double>());
    } catch (const YAML::Exception&) {
      fail(at, "not a number");
    }
    if (!std::isfinite(v.back())) fail(at, "not a finite number");
  }
  return v;
}

}  // namespace

vpHomogeneousMatrix parse_pose_yaml(const YAML::Node& node, const std::string& where) {
  if (!node || !node.IsMap()) fail(where, "expected a pose {t: [x, y, z], tu: [tux, tuy, tuz]}");
  for (const auto& kv : node) {
    // A list or mapping as a key would make as<std::string>() throw yaml-cpp's bad conversion.
    if (kv.first.IsSequence() || kv.first.IsMap()) fail(where, "a key is a list or mapping (expected t, tu or matrix)");
    const std::string key = kv.first.as<std::string>();
    if (key != "t" && key != "tu" && key != "matrix") {
      fail(where, "unknown key '" + key + "' (expected t, tu or matrix)");
    }
  }
  if (node["matrix"]) {
    if (node["t"] || node["tu"]) fail(where, "give either matrix or t and tu, not both");
    const YAML::Node rows = node["matrix"];
    if (!rows.IsSequence() || rows.size() != 4) fail(where + ".matrix", "expected 4 rows");
    vpHomogeneousMatrix m;
    for (unsigned i = 0; i < 4; ++i) {
      const auto r = numbers(rows[i], 4, where + ".matrix[" + std::to_string(i) + "]");
      for (unsigned j = 0; j < 4; ++j) m[i][j] = r[j];
    }
    if (!m.isAnHomogeneousMatrix(1e-4)) fail(where + ".matrix", "not a rigid transform");
    return m;
  }
  double v[6] = {0, 0, 0, 0, 0, 0};
  for (int part = 0; part < 2; ++part) {
    const char* key = part == 0 ? "t" : "tu";
    if (!node[key]) continue;
    const auto xyz = numbers(node[key], 3, where + "." + key);
    for (std::size_t i = 0; i < 3; ++i) v[part * 3 + i] = xyz[i];
  }
  return vpHomogeneousMatrix(vpPoseVector(v[0], v[1], v[2], v[3], v[4], v[5]));
}

void emit_pose_yaml(YAML::Emitter& out, const vpHomogeneousMatrix& a_M_b) {
  vpPoseVector p(a_M_b);
  for (unsigned i = 0; i < 6; ++i) p[i] += 0.0;  // no "-0" in the file
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "t" << YAML::Value << YAML::Flow << std::vector<double>{p[0], p[1], p[2]};
  out << YAML::Key << "tu" << YAML::Value << YAML::Flow << std::vector<double>{p[3], p[4], p[5]};
  out << YAML::EndMap;
}

}  // namespace vbc::app
