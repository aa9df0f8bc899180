#pragma once
// Test helper: the ground truth files of Debian's visp-images-data (notes/visp.md section 2).

#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpPoseVector.h>

namespace vbc::perception::internal {

inline std::filesystem::path visp_images_dir() { return VBC_VISP_IMAGES_DIR; }

/// `AprilTag/ground_truth_detection.txt`: "36h11_id:_N" then four lines "v u" in libapriltag's
/// pixel convention (ViSP 3.5 reports libapriltag's corners unshifted). Returned in ViSP's
/// convention (0.5 px subtracted).
inline std::map<int, std::array<vpImagePoint, 4>> read_regression_corners(
    const std::filesystem::path& file) {
  std::map<int, std::array<vpImagePoint, 4>> out;
  std::ifstream in(file);
  std::string header;
  while (in >> header) {
    const int id = std::stoi(header.substr(header.rfind('_') + 1));
    for (auto& c : out[id]) {
      double v = 0, u = 0;
      in >> v >> u;
      c.set_uv(u - 0.5, v - 0.5);
    }
  }
  return out;
}

/// `AprilTag/ground_truth_pose.txt`: "36h11_id:_N" then "tx ty tz tux tuy tuz".
inline std::map<int, vpHomogeneousMatrix> read_regression_poses(const std::filesystem::path& file) {
  std::map<int, vpHomogeneousMatrix> out;
  std::ifstream in(file);
  std::string header;
  while (in >> header) {
    const int id = std::stoi(header.substr(header.rfind('_') + 1));
    double p[6];
    for (double& x : p) in >> x;
    out[id] = vpHomogeneousMatrix(vpPoseVector(p[0], p[1], p[2], p[3], p[4], p[5]));
  }
  return out;
}

/// `AprilTag/benchmark/640x480/cMo_<id>.txt`: a 4x4 matrix in ViSP's default tag frame.
inline vpHomogeneousMatrix read_benchmark_pose(const std::filesystem::path& file) {
  vpHomogeneousMatrix M;
  std::ifstream in(file);
  M.load(in);
  return M;
}

}  // namespace vbc::perception::internal
