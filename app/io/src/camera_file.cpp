#include "vbc/app/io/camera_file.hpp"

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <spdlog/spdlog.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpXmlParserCamera.h>
#include <yaml-cpp/yaml.h>

#include "vbc/common/atomic_file.hpp"
#include "vbc/common/silence_stdout.hpp"

namespace vbc::app {
namespace fs = std::filesystem;

namespace {

// ViSP itself throws on a zero focal length, in words that name no file: check first.
void check_intrinsics(double px, double py, double u0, double v0, const std::string& source) {
  const std::pair<const char*, double> values[] = {{"px", px}, {"py", py}, {"u0", u0}, {"v0", v0}};
  for (const auto& [name, v] : values) {
    if (!std::isfinite(v)) {
      throw std::invalid_argument(source + ": impossible camera: " + name + " is not a finite number");
    }
  }
  for (const auto& [name, v] : {values[0], values[1]}) {
    if (!(v > 0)) {
      std::ostringstream msg;
      msg << source << ": impossible camera: " << name << " (must be > 0) = " << v;
      throw std::invalid_argument(msg.str());
    }
  }
}

// A matrix field: {rows, cols, data: [...]} (ROS, OpenCV) or the plain list.
YAML::Node matrix_list(const YAML::Node& node) {
  return node.IsMap() && node["data"] ? node["data"] : node;
}

std::vector<double> matrix_data(const YAML::Node& node, const std::string& field, std::size_t n,
                                const fs::path& path) {
  const YAML::Node data = matrix_list(node);
  if (!data.IsSequence() || data.size() < n) {
    throw std::invalid_argument(path.string() + ": field '" + field + "' needs " +
                                std::to_string(n) + " numbers");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) {
    try {
      out.push_back(data[i].as<double>());
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(path.string() + ": field '" + field + "' element " +
                                  std::to_string(i) + " is not a number");
    }
  }
  return out;
}

// kdu such that x_u = x_d (1 + kdu r_d^2) best inverts x_d = x_u (1 + kud r_u^2) over normalised
// radii up to r_max (least squares on a fine grid).
double fit_kdu(double kud, double r_max) {
  double num = 0, den = 0;
  for (int i = 1; i <= 200; ++i) {
    const double r_u = r_max * i / 200.0;
    const double r_d = r_u * (1 + kud * r_u * r_u);
    // r_u = r_d (1 + kdu r_d^2)  =>  kdu * r_d^3 = r_u - r_d
    num += (r_u - r_d) * r_d * r_d * r_d;
    den += std::pow(r_d, 6);
  }
  return den > 0 ? num / den : 0.0;
}

// The name of the first <camera> of a ViSP camera XML: vpXmlParserCamera::parse() only finds
// a camera by its name.
std::string first_camera_name(const fs::path& path) {
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const std::regex name(R"(<camera>[\s\S]*?<name>\s*([^<]*?)\s*</name>)");
  std::smatch m;
  return std::regex_search(text, m, name) ? m[1].str() : std::string();
}

CameraFile load_xml(const fs::path& path) {
  CameraFile out;
  vpXmlParserCamera parser;
  const std::string camera_name = first_camera_name(path);
  // Prefer the model with distortion; fall back to the pinhole one.
  for (const auto model : {vpCameraParameters::perspectiveProjWithDistortion,
                           vpCameraParameters::perspectiveProjWithoutDistortion}) {
    vpCameraParameters cam;
    int status = vpXmlParserCamera::SEQUENCE_ERROR;
    try {
      common::SilenceStdout quiet;
      status = parser.parse(cam, path.string(), camera_name, model);
    } catch (const vpException& e) {
      throw std::invalid_argument(path.string() + ": impossible camera: " + e.getStringMessage());
    }
    if (status == vpXmlParserCamera::SEQUENCE_OK) {
      out.cam = cam;
      out.width = parser.getWidth();
      out.height = parser.getHeight();
      out.name = parser.getCameraName();
      return out;
    }
  }
  throw std::invalid_argument("cannot read camera file '" + path.string() +
                              "': not a ViSP camera XML with a <camera> of model perspective");
}

CameraFile load_yaml(const fs::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("cannot read camera file '" + path.string() + "': " + e.what());
  }
  // yaml-cpp throws on operator[] of a scalar and on every failed conversion, in words that name
  // no file (found by fuzzing, tests/fuzz/regressions/camera_yaml/): check each shape first.
  if (!root.IsMap()) {
    throw std::invalid_argument(path.string() + ": expected a YAML mapping (ROS camera_info or OpenCV YAML)");
  }
  const YAML::Node k_node = root["camera_matrix"] ? root["camera_matrix"] : root["K"];
  if (!k_node) {
    throw std::invalid_argument(path.string() + ": no 'camera_matrix' (ROS camera_info or OpenCV YAML)");
  }
  const auto k = matrix_data(k_node, "camera_matrix", 9, path);
  auto scalar = [&](const char* key, auto fallback) {
    const YAML::Node n = root[key];
    if (!n) return fallback;
    try {
      return n.as<decltype(fallback)>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(path.string() + ": field '" + key + "' has a bad value '" +
                                  YAML::Dump(n) + "'");
    }
  };
  CameraFile out;
  out.width = scalar("image_width", 0U);
  out.height = scalar("image_height", 0U);
  out.name = scalar("camera_name", std::string());
  std::vector<double> d(5, 0.0);
  if (const auto dn = root["distortion_coefficients"] ? root["distortion_coefficients"] : root["D"]) {
    const YAML::Node data = matrix_list(dn);
    const std::size_t n = data.IsSequence() ? std::min<std::size_t>(5, data.size()) : 5;
    const auto got = matrix_data(dn, "distortion_coefficients", n, path);
    std::copy(got.begin(), got.end(), d.begin());
  }
  const std::string model = scalar("distortion_model", std::string("plumb_bob"));
  if (model != "plumb_bob" && model != "rational_polynomial") {
    throw std::invalid_argument(path.string() + ": distortion_model '" + model +
                                "' is not supported (plumb_bob only)");
  }
  check_intrinsics(k[0], k[4], k[2], k[5], path.string());
  if (d[0] == 0.0) {
    out.cam.initPersProjWithoutDistortion(k[0], k[4], k[2], k[5]);
  } else {
    if (d[1] != 0.0 || d[2] != 0.0 || d[3] != 0.0 || d[4] != 0.0) {
      spdlog::warn("{}: ViSP's radial model keeps k1 only; k2, p1, p2, k3 are ignored", path.string());
    }
    // Fit kdu over the image's half-diagonal (or a 60 degree field when the size is unknown).
    const double r_max = out.width > 0 ? std::hypot(out.width / 2.0 / k[0], out.height / 2.0 / k[4]) : 0.6;
    out.cam.initPersProjWithDistortion(k[0], k[4], k[2], k[5], d[0], fit_kdu(d[0], r_max));
  }
  return out;
}

}  // namespace

void check_camera(const CameraFile& c, const std::string& source) {
  auto bad = [&](const std::string& what, double v) {
    std::ostringstream msg;
    msg << source << ": impossible camera: " << what << " = " << v;
    throw std::invalid_argument(msg.str());
  };
  const auto& cam = c.cam;
  for (const auto& [what, v] : {std::pair<const char*, double>{"px", cam.get_px()}, {"py", cam.get_py()}}) {
    if (!(v > 0) || !std::isfinite(v)) bad(std::string(what) + " (must be > 0)", v);
  }
  if (!std::isfinite(cam.get_u0())) bad("u0", cam.get_u0());
  if (!std::isfinite(cam.get_v0())) bad("v0", cam.get_v0());
  if (!std::isfinite(cam.get_kud()) || !std::isfinite(cam.get_kdu())) bad("kud", cam.get_kud());
  if (c.width > 0 && (cam.get_u0() < 0 || cam.get_u0() > c.width)) bad("u0 (outside the image width)", cam.get_u0());
  if (c.height > 0 && (cam.get_v0() < 0 || cam.get_v0() > c.height)) bad("v0 (outside the image height)", cam.get_v0());
}

CameraFile load_camera_file(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw std::invalid_argument("cannot read camera file '" + path.string() + "'");
  const auto ext = path.extension().string();
  CameraFile out;
  if (ext == ".xml") {
    out = load_xml(path);
  } else if (ext == ".yaml" || ext == ".yml") {
    out = load_yaml(path);
  } else {
    throw std::invalid_argument("camera file '" + path.string() + "': expected .xml (ViSP) or .yaml (ROS/OpenCV)");
  }
  check_camera(out, path.string());
  return out;
}

vpCameraParameters parse_intrinsics(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument("--intrinsics '" + text + "': '" + item + "' is not a number");
    }
  }
  if (v.size() != 4) throw std::invalid_argument("--intrinsics '" + text + "': expected px,py,u0,v0");
  check_intrinsics(v[0], v[1], v[2], v[3], "--intrinsics");
  CameraFile c;
  c.cam.initPersProjWithoutDistortion(v[0], v[1], v[2], v[3]);
  check_camera(c, "--intrinsics");
  return c.cam;
}

void save_camera_xml(const fs::path& path, const CameraFile& camera) {
  check_camera(camera, path.string());
  const auto temp = common::temporary_sibling(path);
  const std::string name = camera.name.empty() ? "camera" : camera.name;
  vpXmlParserCamera parser;
  vpCameraParameters pinhole;
  pinhole.initPersProjWithoutDistortion(camera.cam.get_px(), camera.cam.get_py(),
                                        camera.cam.get_u0(), camera.cam.get_v0());
  const bool distorted = camera.cam.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion;
  // With distortion the pinhole model written beside it is the calibration's own pinhole
  // part, so readers that ask for the model without distortion get a usable camera.
  bool ok = parser.save(pinhole, temp.string(), name, camera.width, camera.height,
                        "written by vbc") == vpXmlParserCamera::SEQUENCE_OK;
  if (ok && distorted) {
    vpXmlParserCamera second;
    ok = second.save(camera.cam, temp.string(), name, camera.width, camera.height) == vpXmlParserCamera::SEQUENCE_OK;
  }
  if (!ok) {
    std::error_code ec;
    fs::remove(temp, ec);
    throw std::runtime_error("cannot write camera file '" + path.string() + "'");
  }
  common::commit_file(temp, path);
}

void save_camera_yaml(const fs::path& path, const std::string& name, unsigned width, unsigned height,
                      const cv::Matx33d& k, const cv::Vec<double, 5>& d) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  auto matrix = [&out](const char* key, int rows, int cols, const std::vector<double>& data) {
    out << YAML::Key << key << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "rows" << YAML::Value << rows << YAML::Key << "cols" << YAML::Value << cols;
    out << YAML::Key << "data" << YAML::Value << YAML::Flow << data << YAML::EndMap;
  };
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << width;
  out << YAML::Key << "image_height" << YAML::Value << height;
  out << YAML::Key << "camera_name" << YAML::Value << (name.empty() ? "camera" : name);
  matrix("camera_matrix", 3, 3, {k(0, 0), k(0, 1), k(0, 2), k(1, 0), k(1, 1), k(1, 2), k(2, 0), k(2, 1), k(2, 2)});
  out << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
  matrix("distortion_coefficients", 1, 5, {d[0], d[1], d[2], d[3], d[4]});
  matrix("rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  matrix("projection_matrix", 3, 4, {k(0, 0), 0, k(0, 2), 0, 0, k(1, 1), k(1, 2), 0, 0, 0, 1, 0});
  out << YAML::EndMap;
  common::AtomicFile file(path);
  file.stream() << out.c_str() << '\n';
  file.commit();
}

}  // namespace vbc::app
