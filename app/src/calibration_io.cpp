#include "vbc/app/calibration_io.hpp"

#include <algorithm>
#include <iostream>
#include <set>
#include <stdexcept>

#include <visp3/core/vpException.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/io/vpImageIo.h>

#include "vbc/app/atomic_file.hpp"

namespace vbc::app {
namespace fs = std::filesystem;

std::vector<fs::path> expand_image_inputs(const std::vector<std::string>& inputs) {
  static const std::set<std::string> kImageExtensions = {".png", ".jpg", ".jpeg", ".pgm", ".ppm",
                                                         ".bmp", ".tif", ".tiff"};
  std::vector<fs::path> out;
  for (const auto& input : inputs) {
    const fs::path p(input);
    if (fs::is_directory(p)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(p)) {
        auto ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (e.is_regular_file() && kImageExtensions.count(ext)) files.push_back(e.path());
      }
      if (files.empty()) throw std::invalid_argument("folder '" + input + "' holds no images");
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else if (fs::exists(p)) {
      out.push_back(p);
    } else {
      throw std::invalid_argument("no such image or folder: '" + input + "'");
    }
  }
  return out;
}

vpImage<unsigned char> read_grey_image(const fs::path& path) {
  vpImage<unsigned char> image;
  try {
    vpImageIo::read(image, path.string());
  } catch (const vpException& e) {
    throw std::invalid_argument("cannot read image '" + path.string() + "': " + e.getStringMessage());
  }
  if (image.getSize() == 0) throw std::invalid_argument("image '" + path.string() + "' is empty");
  return image;
}

nlohmann::json pose_json(const vpHomogeneousMatrix& m) {
  const vpPoseVector p(m);
  nlohmann::json matrix = nlohmann::json::array();
  for (unsigned i = 0; i < 4; ++i) matrix.push_back({m[i][0], m[i][1], m[i][2], m[i][3]});
  return {{"t", {p[0], p[1], p[2]}}, {"tu", {p[3], p[4], p[5]}}, {"matrix", matrix}};
}

void emit_pose_yaml(YAML::Emitter& out, const vpHomogeneousMatrix& m) {
  const vpPoseVector p(m);
  out << YAML::BeginMap;
  out << YAML::Key << "t" << YAML::Value << YAML::Flow << std::vector<double>{p[0], p[1], p[2]};
  out << YAML::Key << "tu" << YAML::Value << YAML::Flow << std::vector<double>{p[3], p[4], p[5]};
  out << YAML::EndMap;
}

vpHomogeneousMatrix parse_pose_yaml(const YAML::Node& node, const std::string& what) {
  auto numbers = [&](const YAML::Node& n, std::size_t count, const std::string& field) {
    if (!n || !n.IsSequence() || n.size() != count) {
      throw std::invalid_argument(what + ": '" + field + "' needs " + std::to_string(count) + " numbers");
    }
    std::vector<double> v;
    for (const auto& x : n) {
      try {
        v.push_back(x.as<double>());
      } catch (const YAML::Exception&) {
        throw std::invalid_argument(what + ": '" + field + "' holds a non-number");
      }
      if (!std::isfinite(v.back())) throw std::invalid_argument(what + ": '" + field + "' holds a non-finite number");
    }
    return v;
  };
  if (!node || !node.IsMap()) throw std::invalid_argument(what + ": expected a pose {t: [x,y,z], tu: [..]}");
  if (node["matrix"]) {
    const auto rows = node["matrix"];
    if (!rows.IsSequence() || rows.size() != 4) throw std::invalid_argument(what + ": 'matrix' needs 4 rows");
    vpHomogeneousMatrix m;
    for (unsigned i = 0; i < 3; ++i) {
      const auto r = numbers(rows[i], 4, "matrix row " + std::to_string(i));
      for (unsigned j = 0; j < 4; ++j) m[i][j] = r[j];
    }
    if (!m.isAnHomogeneousMatrix(1e-4)) throw std::invalid_argument(what + ": 'matrix' is not a rigid transform");
    return m;
  }
  const auto t = numbers(node["t"], 3, "t");
  const auto tu = numbers(node["tu"], 3, "tu");
  return vpHomogeneousMatrix(t[0], t[1], t[2], tu[0], tu[1], tu[2]);
}

void write_json_report(const nlohmann::json& report, const std::string& target) {
  if (target == "-") {
    std::cout << report.dump(2) << '\n';
    return;
  }
  AtomicFile file(target);
  file.stream() << report.dump(2) << '\n';
  file.commit();
}

void write_yaml_file(const YAML::Emitter& out, const fs::path& path) {
  AtomicFile file(path);
  file.stream() << out.c_str() << '\n';
  file.commit();
}

}  // namespace vbc::app
