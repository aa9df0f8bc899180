// dataset.json and episode.json of the episode dataset (DESIGN.md "File formats").
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vbc/common/atomic_file.hpp"
#include "frames_csv.hpp"
#include "json_number.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json parse_json_file(const fs::path& file) {
  const std::string text = common::read_text(file);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error("'" + file.string() + "' is not valid JSON: " + e.what());
  }
}

template <typename T>
T field(const json& j, const char* key, const fs::path& file) {
  try {
    if constexpr (std::is_arithmetic_v<T>) {
      return detail::get_number<T>(j.at(key));
    } else {
      return j.at(key).get<T>();
    }
  } catch (const json::exception& e) {
    throw std::runtime_error("'" + file.string() + "': field '" + key + "' missing or of the " +
                             "wrong type (" + e.what() + ")");
  } catch (const std::out_of_range& e) {
    throw std::runtime_error("'" + file.string() + "': field '" + key + "' = " + e.what());
  }
}

// A field that may be absent (then `fallback`); present, it must have the right type. json's
// value() would throw its own type_error, which names no file (tests/fuzz/regressions/).
template <typename T>
T optional_field(const json& j, const char* key, const T& fallback, const fs::path& file) {
  return j.contains(key) ? field<T>(j, key, file) : fallback;
}

json camera_to_json(const CameraSpec& c) {
  return {{"name", c.name}, {"width_px", c.width_px}, {"height_px", c.height_px},
          {"px", c.px},     {"py", c.py},             {"u0", c.u0},
          {"v0", c.v0}};
}

CameraSpec camera_from_json(const json& j, const fs::path& file) {
  CameraSpec c;
  c.name = field<std::string>(j, "name", file);
  c.width_px = optional_field(j, "width_px", 0, file);
  c.height_px = optional_field(j, "height_px", 0, file);
  c.px = optional_field(j, "px", 0.0, file);
  c.py = optional_field(j, "py", 0.0, file);
  c.u0 = optional_field(j, "u0", 0.0, file);
  c.v0 = optional_field(j, "v0", 0.0, file);
  return c;
}

}  // namespace

bool is_roi_kind(const std::string& roi) {
  return roi == "object_box" || roi == "object_window" || roi == "table_window";
}

bool square_crop(const std::string& roi_kind) { return roi_kind != "table_window"; }

DatasetInfo read_dataset_info(const fs::path& root) {
  const fs::path file = root / "dataset.json";
  if (!fs::is_regular_file(file)) {
    throw std::runtime_error("'" + root.string() + "' is not an episode dataset: no dataset.json");
  }
  const json j = parse_json_file(file);
  if (!j.is_object()) throw std::runtime_error("'" + file.string() + "': not a JSON object");
  DatasetInfo info;
  const json classes = j.value("classes", json::object());
  if (!classes.is_object()) {
    throw std::runtime_error("'" + file.string() + "': field 'classes' must be an object");
  }
  try {
    info.object_classes = classes.value(kObjectHead, std::vector<std::string>{});
    info.action_classes = classes.value(kActionHead, std::vector<std::string>{});
  } catch (const json::exception& e) {
    throw std::runtime_error("'" + file.string() + "': 'classes' must map head names to lists " +
                             "of strings (" + e.what() + ")");
  }
  if (info.object_classes.empty() && info.action_classes.empty()) {
    throw std::runtime_error("'" + file.string() + "': no class names for any head");
  }
  info.fps = field<double>(j, "fps", file);
  if (!(info.fps > 0.0)) throw std::runtime_error("'" + file.string() + "': fps must be > 0");
  for (const auto& c : j.value("cameras", json::array())) info.cameras.push_back(camera_from_json(c, file));
  info.source = optional_field(j, "source", std::string{}, file);
  info.roi = optional_field(j, "roi", std::string("object_box"), file);
  if (!is_roi_kind(info.roi)) {
    throw std::runtime_error("'" + file.string() + "': roi must be \"object_box\", \"object_window\" or \"table_window\", not \"" +
                             info.roi + "\"");
  }
  return info;
}

void write_dataset_info(const fs::path& root, const DatasetInfo& info) {
  json j;
  j["format"] = "vbc-episodes";
  j["version"] = 1;
  j["classes"] = {{kObjectHead, info.object_classes}, {kActionHead, info.action_classes}};
  j["fps"] = info.fps;
  j["cameras"] = json::array();
  for (const auto& c : info.cameras) j["cameras"].push_back(camera_to_json(c));
  j["source"] = info.source;
  j["roi"] = info.roi;
  fs::create_directories(root);
  common::write_text_atomically(root / "dataset.json", j.dump(2) + "\n");
}

EpisodeInfo read_episode_info(const fs::path& file) {
  const json j = parse_json_file(file);
  if (!j.is_object()) throw std::runtime_error("'" + file.string() + "': not a JSON object");
  EpisodeInfo info;
  info.seed = optional_field(j, "seed", std::uint64_t{0}, file);
  info.scenario = optional_field(j, "scenario", std::string{}, file);
  info.success = optional_field(j, "success", false, file);
  for (const auto& o : j.value("objects", json::array())) {
    info.objects.push_back({field<std::string>(o, "name", file), optional_field(o, "class", std::string{}, file)});
  }
  if (j.contains("camera")) info.camera = camera_from_json(j["camera"], file);
  if (j.contains("files")) {
    const json& files = j["files"];
    if (!files.is_object()) throw std::runtime_error("'" + file.string() + "': files must be an object");
    for (auto it = files.begin(); it != files.end(); ++it) {
      const std::string crc = field<std::string>(it.value(), "crc32", file);
      FileDigest d;
      d.bytes = field<std::uint64_t>(it.value(), "bytes", file);
      const bool hex = crc.size() == 8 && std::all_of(crc.begin(), crc.end(), [](char c) {
        return std::isxdigit(static_cast<unsigned char>(c)) != 0;
      });
      if (!hex) {
        throw std::runtime_error("'" + file.string() + "': files." + it.key() + ".crc32 = '" + crc +
                                 "': 8 hexadecimal digits expected");
      }
      d.crc32 = static_cast<std::uint32_t>(std::stoul(crc, nullptr, 16));
      info.files[it.key()] = d;
    }
  }
  return info;
}

namespace detail {
std::string episode_info_json(const EpisodeInfo& info) {
  json j;
  j["seed"] = info.seed;
  j["scenario"] = info.scenario;
  j["success"] = info.success;
  j["objects"] = json::array();
  for (const auto& o : info.objects) j["objects"].push_back({{"name", o.name}, {"class", o.class_name}});
  j["camera"] = camera_to_json(info.camera);
  if (!info.files.empty()) {
    j["files"] = json::object();
    for (const auto& [name, d] : info.files) {
      char crc[9];
      std::snprintf(crc, sizeof crc, "%08x", static_cast<unsigned>(d.crc32));
      j["files"][name] = {{"bytes", d.bytes}, {"crc32", crc}};
    }
  }
  return j.dump(2) + "\n";
}

}  // namespace detail

}  // namespace vbc::policy
