#include "vbc/policy/model_info.hpp"

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vbc/common/atomic_file.hpp"
#include "json_number.hpp"
#include "model_json.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;
using nlohmann::json;

ModelInfo read_model_info(const fs::path& dir) {
  const fs::path file = dir / "model.json";
  if (!fs::is_regular_file(file)) {
    throw std::runtime_error("model directory '" + dir.string() + "' has no model.json");
  }
  return detail::parse_model_info(common::read_text(file), file.string());
}

namespace detail {

ModelInfo parse_model_info(const std::string& text, const std::string& where) {
  try {
    const json j = json::parse(text);
    ModelInfo info;
    info.arch = parse_arch(j.at("arch").get<std::string>());
    info.input_size = get_number<int>(j.at("input_size"));
    info.roi_margin = j.at("roi_margin").get<double>();
    info.roi = j.value("roi", std::string("object_box"));
    if (!is_roi_kind(info.roi)) throw std::runtime_error("roi must be object_box, object_window or table_window");
    info.channels = j.contains("channels") ? get_number<int>(j["channels"]) : 3;  // absent before grey input
    if (info.channels != 1 && info.channels != 3) throw std::runtime_error("channels must be 1 or 3");
    const auto& n = j.at("normalisation");
    const auto mean = n.at("mean").get<std::vector<float>>();
    const auto std = n.at("std").get<std::vector<float>>();
    if (mean.size() != static_cast<std::size_t>(info.channels) || std.size() != mean.size()) {
      throw std::runtime_error("normalisation mean and std need one value per channel (" +
                               std::to_string(info.channels) + ")");
    }
    for (std::size_t c = 0; c < 3; ++c) {
      info.norm.mean[c] = mean[info.channels == 1 ? 0 : c];
      info.norm.std[c] = std[info.channels == 1 ? 0 : c];
    }
    for (const auto& h : j.at("heads")) {
      info.heads.push_back({h.at("name").get<std::string>(), h.at("classes").get<std::vector<std::string>>()});
      if (info.heads.back().classes.size() < 2) throw std::runtime_error("a head needs >= 2 classes");
    }
    if (info.heads.empty()) throw std::runtime_error("no heads");
    if (info.input_size < 8) throw std::runtime_error("input_size < 8");
    for (float s : info.norm.std) {
      if (!(s > 0.0F)) throw std::runtime_error("normalisation std must be > 0");
    }
    if (j.contains("training")) {
      const json& t = j["training"];
      info.epochs_trained = t.contains("epochs_trained") ? get_number<int>(t["epochs_trained"]) : 0;
      info.val_accuracy = j["training"].value("val_accuracy", std::vector<double>{});
      if (t.contains("action_lookahead_s")) info.action_lookahead_s = get_number<double>(t["action_lookahead_s"]);
    }
    if (j.contains("recipe") && j["recipe"].is_object() && j["recipe"].contains("action_lookahead_s")) {
      info.action_lookahead_s = get_number<double>(j["recipe"]["action_lookahead_s"]);
    }
    info.action_model = j.value("action_model", std::string());
    if (info.action_model.find("..") != std::string::npos || (!info.action_model.empty() && info.action_model[0] == '/')) {
      throw std::runtime_error("action_model must be a folder inside the model directory");
    }
    if (!(info.action_lookahead_s >= 0 && info.action_lookahead_s <= 10)) {
      throw std::runtime_error("action_lookahead_s must be within [0, 10] s");
    }
    return info;
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + where + "' is malformed: " + e.what());
  }
}

}  // namespace detail

std::string model_info_json(const ModelInfo& info) {
  json j;
  j["format"] = "vbc-policy";
  j["version"] = 1;
  j["arch"] = arch_name(info.arch);
  j["input_size"] = info.input_size;
  j["channels"] = info.channels;
  j["input"] = {{"layout", "NCHW"}, {"channels", info.channels == 1 ? "grey" : "RGB"}, {"scale", "x / 255"},
                {"crop", square_crop(info.roi) ? "square around the ROI, side = max(w, h) * (1 + 2 roi_margin)"
                                               : "the ROI grown by roi_margin of its sides, stretched to the square input"}};
  j["roi_margin"] = info.roi_margin;
  j["roi"] = info.roi;
  if (info.channels == 1) {
    j["normalisation"] = {{"mean", {info.norm.mean[0]}}, {"std", {info.norm.std[0]}}};
  } else {
    j["normalisation"] = {{"mean", info.norm.mean}, {"std", info.norm.std}};
  }
  j["heads"] = json::array();
  for (const auto& h : info.heads) j["heads"].push_back({{"name", h.name}, {"classes", h.classes}, {"output", h.name}});
  j["training"] = {{"epochs_trained", info.epochs_trained}, {"val_accuracy", info.val_accuracy},
                   {"action_lookahead_s", info.action_lookahead_s}};
  if (!info.action_model.empty()) j["action_model"] = info.action_model;
  return j.dump(2) + "\n";
}

std::size_t parameter_count(Arch arch, int input_size, const std::vector<int>& head_classes, int channels) {
  const auto c = static_cast<std::size_t>(channels);
  std::size_t n = 0;
  std::size_t features = 0;
  if (arch == Arch::kPaper) {
    const auto s = static_cast<std::size_t>(input_size / 4);
    n += 3 * 3 * c * 32 + 32;
    n += 3 * 3 * 32 * 64 + 64;
    n += s * s * 64 * 128 + 128;
    features = 128;
  } else {
    // Convolutions without bias, each followed by batch normalisation (scale and shift).
    const std::size_t ch[] = {c, 16, 32, 64, 128};
    for (int i = 0; i < 4; ++i) n += 9 * ch[i] * ch[i + 1] + 2 * ch[i + 1];
    features = 128;
  }
  for (int k : head_classes) n += features * static_cast<std::size_t>(k) + static_cast<std::size_t>(k);
  return n;
}

}  // namespace vbc::policy
