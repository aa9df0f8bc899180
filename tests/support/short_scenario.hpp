#pragma once
// Test support: the bundled sort3 scenario cut to a short time limit, its URDF path made
// absolute so the copy works from any folder; `edit` may change it further.

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <yaml-cpp/yaml.h>

namespace vbc::test {

inline std::filesystem::path write_short_sort3(const std::filesystem::path& file, double time_limit_s,
                                               const std::function<void(YAML::Node&)>& edit = {}) {
  YAML::Node scenario = YAML::LoadFile(std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml");
  scenario["arm"]["urdf"] = std::string(VBC_ASSETS_DIR) + "/arm/vbc_arm.urdf";
  scenario["time_limit"] = time_limit_s;
  if (edit) edit(scenario);
  std::ofstream(file) << YAML::Dump(scenario);
  return file;
}

}  // namespace vbc::test
