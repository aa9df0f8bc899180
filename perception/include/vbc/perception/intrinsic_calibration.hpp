#pragma once
/// @file
/// Camera intrinsics from several views of a planar calibration board: ViSP's virtual visual
/// servoing calibration (vpCalibration), with the parameters' standard deviations from the
/// Jacobian at the solution, and OpenCV's k1, k2, p1, p2, k3 model for OpenCV/ROS files.

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/perception/calibration_board.hpp"

namespace vbc::perception {

enum class DistortionModel {
  kNone,    ///< pinhole px, py, u0, v0
  kRadial,  ///< plus ViSP's kud/kdu (OpenCV: k1, k2, p1, p2, k3)
};

struct IntrinsicCalibrationConfig {
  DistortionModel distortion = DistortionModel::kNone;
  /// Views needed (>= 3: fewer do not constrain a planar-target calibration).
  int min_views = 3;
  /// Correspondences needed in one view for it to count (>= 6).
  int min_points_per_view = 8;
  /// Calibration is refused as degenerate when the standard deviation of px or py exceeds
  /// this fraction of its value (all views nearly fronto-parallel, or too few).
  double max_relative_focal_std = 0.02;
  /// Views whose board normals all lie within this angle of each other are degenerate (a
  /// planar target seen from parallel directions does not fix the focal length), degrees.
  double min_normal_spread_deg = 10.0;

  /// @throws std::invalid_argument naming the field, its value and the rule.
  void validate() const;
};

struct IntrinsicCalibrationResult {
  vpCameraParameters cam;                  ///< with kud/kdu when the model is radial
  double reprojection_rms_px = 0;          ///< over all points of all views
  std::vector<double> view_rms_px;         ///< per view, in input order
  std::vector<vpHomogeneousMatrix> c_M_b;  ///< board pose per view
  /// One-sigma standard deviations of px, py, u0, v0 (and kud when radial), from the
  /// Gauss-Newton covariance s^2 (J^T J)^-1 at the solution.
  double px_std = 0, py_std = 0, u0_std = 0, v0_std = 0, kud_std = 0;
  std::size_t point_count = 0;
};

/// Calibrates from board views (each with >= min_points_per_view correspondences).
/// @throws std::runtime_error with what to change: too few views, a degenerate set of views
/// (nearly fronto-parallel), or a calibration that does not converge.
IntrinsicCalibrationResult calibrate_intrinsics(const std::vector<BoardView>& views,
                                                unsigned image_width, unsigned image_height,
                                                const IntrinsicCalibrationConfig& config);

/// OpenCV's camera matrix and distortion (k1, k2, p1, p2, k3) over the same views
/// (cv::calibrateCamera started from `initial`), for OpenCV/ROS camera files.
struct OpenCvCalibration {
  cv::Matx33d camera_matrix;
  cv::Vec<double, 5> distortion;  ///< all zero for DistortionModel::kNone
  double reprojection_rms_px = 0;
};
OpenCvCalibration calibrate_intrinsics_opencv(const std::vector<BoardView>& views,
                                              unsigned image_width, unsigned image_height,
                                              DistortionModel model,
                                              const vpCameraParameters& initial);

/// Reprojection residuals (u, v interleaved, pixels) of a view through c_M_b and cam
/// (ViSP's projection, kud applied when the camera has distortion).
std::vector<double> reprojection_residuals(const BoardView& view, const vpHomogeneousMatrix& c_M_b,
                                           const vpCameraParameters& cam);

}  // namespace vbc::perception
