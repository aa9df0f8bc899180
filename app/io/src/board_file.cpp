#include "vbc/app/io/board_file.hpp"

#include <regex>
#include <set>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "vbc/common/atomic_file.hpp"

namespace vbc::app {
namespace fs = std::filesystem;
using perception::BoardSpec;
using perception::BoardType;

namespace {

template <typename T>
T required(const YAML::Node& root, const std::string& key, const fs::path& path) {
  const auto node = root[key];
  if (!node) throw std::invalid_argument(path.string() + ": missing field '" + key + "'");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(path.string() + ": field '" + key + "' has a bad value '" +
                                YAML::Dump(node) + "'");
  }
}

}  // namespace

BoardSpec load_board_file(const fs::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument("cannot read board file '" + path.string() + "'");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path.string() + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw std::invalid_argument(path.string() + ": expected a YAML mapping");
  static const std::set<std::string> known = {"type", "rows", "cols", "family", "first_id",
                                              "tag_size", "spacing", "square", "pitch", "ids",
                                              "dpi", "image"};
  for (const auto& kv : root) {
    // A list or mapping as a key ("? [a]"): as<std::string>() would throw yaml-cpp's bad
    // conversion, which names no file (tests/fuzz/regressions/board/).
    if (kv.first.IsSequence() || kv.first.IsMap()) {
      throw std::invalid_argument(path.string() + ": field name '" + YAML::Dump(kv.first) +
                                  "' is not a plain name");
    }
    const auto key = kv.first.as<std::string>();
    if (!known.count(key)) throw std::invalid_argument(path.string() + ": unknown field '" + key + "'");
  }
  BoardSpec spec;
  spec.type = perception::parse_board_type(required<std::string>(root, "type", path));
  spec.rows = required<int>(root, "rows", path);
  spec.cols = required<int>(root, "cols", path);
  switch (spec.type) {
    case BoardType::kAprilTag:
      spec.family = perception::parse_tag_family(required<std::string>(root, "family", path));
      spec.first_id = required<int>(root, "first_id", path);
      spec.tag_size_m = required<double>(root, "tag_size", path);
      spec.spacing_m = required<double>(root, "spacing", path);
      break;
    case BoardType::kChessboard:
      spec.spacing_m = required<double>(root, "square", path);
      break;
    case BoardType::kCircles:
      spec.spacing_m = required<double>(root, "spacing", path);
      break;
  }
  try {
    spec.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
  return spec;
}

void save_board_file(const BoardSpec& spec, double dpi, const fs::path& path) {
  spec.validate();
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::Comment("vbc calibration board (metres); board frame: origin at the first "
                       "feature, x along a row, y up, z out of the board");
  out << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << perception::board_type_name(spec.type);
  out << YAML::Key << "rows" << YAML::Value << spec.rows;
  out << YAML::Key << "cols" << YAML::Value << spec.cols;
  if (spec.type == BoardType::kAprilTag) {
    out << YAML::Key << "family" << YAML::Value << std::string(perception::family_name(spec.family));
    out << YAML::Key << "first_id" << YAML::Value << spec.first_id;
    out << YAML::Key << "tag_size" << YAML::Value << spec.tag_size_m;
    out << YAML::Key << "spacing" << YAML::Value << spec.spacing_m;
    out << YAML::Key << "ids" << YAML::Value << YAML::BeginSeq;
    for (int r = 0; r < spec.rows; ++r) {
      out << YAML::Flow << YAML::BeginSeq;
      for (int c = 0; c < spec.cols; ++c) out << spec.tag_id(r, c);
      out << YAML::EndSeq;
    }
    out << YAML::EndSeq;
  } else if (spec.type == BoardType::kChessboard) {
    out << YAML::Key << "square" << YAML::Value << spec.spacing_m;
  } else {
    out << YAML::Key << "spacing" << YAML::Value << spec.spacing_m;
  }
  out << YAML::Key << "pitch" << YAML::Value << spec.pitch_m();
  out << YAML::Key << "dpi" << YAML::Value << dpi;
  out << YAML::EndMap;
  common::AtomicFile file(path);
  file.stream() << out.c_str() << '\n';
  file.commit();
}

BoardSpec parse_board_argument(const std::string& text) {
  static const std::regex grid(R"((chessboard|circles):(\d+)x(\d+):([0-9.eE+-]+))");
  std::smatch m;
  if (std::regex_match(text, m, grid)) {
    BoardSpec spec;
    spec.type = perception::parse_board_type(m[1]);
    spec.cols = std::stoi(m[2]);
    spec.rows = std::stoi(m[3]);
    try {
      spec.spacing_m = std::stod(m[4]);
    } catch (const std::exception&) {
      throw std::invalid_argument("--board " + text + ": '" + m[4].str() + "' is not a size in metres");
    }
    spec.validate();
    return spec;
  }
  if (text.rfind("chessboard:", 0) == 0 || text.rfind("circles:", 0) == 0) {
    throw std::invalid_argument("--board " + text +
                                ": expected chessboard:COLSxROWS:SQUARE or circles:COLSxROWS:SPACING "
                                "(e.g. chessboard:9x6:0.025)");
  }
  const std::string file = text.rfind("apriltag:", 0) == 0 ? text.substr(9) : text;
  return load_board_file(file);
}

}  // namespace vbc::app
