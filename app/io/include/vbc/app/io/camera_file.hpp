#pragma once
/// @file
/// Camera files: ViSP XML (vpXmlParserCamera), read and written, and OpenCV/ROS camera_info
/// YAML, read and written (plumb_bob: k1, k2, p1, p2, k3).

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <visp3/core/vpCameraParameters.h>

namespace vbc::app {

struct CameraFile {
  vpCameraParameters cam;   ///< ViSP model; kud/kdu when the file has radial distortion
  unsigned width = 0;       ///< image size, 0 when the file does not say
  unsigned height = 0;
  std::string name;         ///< camera name in the file
};

/// Reads a camera file by extension: .xml (ViSP; the first camera, the model with distortion
/// when present) or .yaml/.yml (ROS camera_info or OpenCV calibration output). Plumb-bob
/// distortion maps to ViSP's kud = k1 (exact when k2, p1, p2, k3 are zero; otherwise a warning
/// is logged) and a kdu fitted to invert it over the image.
/// @throws std::invalid_argument naming the file and the bad field or value.
CameraFile load_camera_file(const std::filesystem::path& path);

/// `--intrinsics px,py,u0,v0`. @throws std::invalid_argument for another form or bad values.
vpCameraParameters parse_intrinsics(const std::string& text);

/// Writes a ViSP XML camera file atomically (both the model without distortion and, when `cam`
/// has distortion, the one with it, under one camera name).
void save_camera_xml(const std::filesystem::path& path, const CameraFile& camera);

/// Writes a ROS camera_info YAML (also read by OpenCV-based tools) atomically.
void save_camera_yaml(const std::filesystem::path& path, const std::string& name, unsigned width,
                      unsigned height, const cv::Matx33d& camera_matrix,
                      const cv::Vec<double, 5>& distortion);

/// Checks that intrinsics describe a camera: px, py > 0, all finite, and the principal point
/// inside the image when its size is known. @throws std::invalid_argument naming the value.
void check_camera(const CameraFile& camera, const std::string& source);

}  // namespace vbc::app
