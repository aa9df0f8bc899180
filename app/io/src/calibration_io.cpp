#include "vbc/app/io/calibration_io.hpp"

#include <algorithm>
#include <iostream>
#include <set>
#include <stdexcept>

#include <visp3/core/vpException.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/io/vpImageIo.h>

#include "vbc/app/io/image_header.hpp"
#include "vbc/common/atomic_file.hpp"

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
  check_declared_image_size(path);  // before the decoder allocates what the header asks for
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

void write_json_report(const nlohmann::json& report, const std::string& target) {
  if (target == "-") {
    std::cout << report.dump(2) << '\n';
    return;
  }
  common::AtomicFile file(target);
  file.stream() << report.dump(2) << '\n';
  file.commit();
}

void write_yaml_file(const YAML::Emitter& out, const fs::path& path) {
  common::AtomicFile file(path);
  file.stream() << out.c_str() << '\n';
  file.commit();
}

}  // namespace vbc::app
