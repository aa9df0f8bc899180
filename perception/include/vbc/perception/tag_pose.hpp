#pragma once
/// @file
/// Pose of one AprilTag from its four corners: ViSP's vpPose (a linear estimate refined by
/// virtual visual servoing), both solutions of the planar ambiguity, lens distortion applied.

#include <array>
#include <limits>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpPoint.h>

namespace vbc::perception {

/// Result of estimate_tag_pose().
struct TagPose {
  /// Pose of the tag in the camera (ViSP's default tag frame: origin at the tag centre, x right,
  /// y up, z out of the tag face; metres).
  vpHomogeneousMatrix c_M_t;
  /// RMS distance between the measured corners and the corners projected through c_M_t, px.
  double reprojection_rms_px = std::numeric_limits<double>::infinity();
  /// The other solution of the planar ambiguity (the "flipped" pose), when one exists; left as
  /// IPPE gives it (unrefined) when its fit is clearly worse.
  bool has_alternative = false;
  vpHomogeneousMatrix alternative_c_M_t;
  /// Its reprojection RMS, px (infinity when there is no alternative).
  double alternative_reprojection_rms_px = std::numeric_limits<double>::infinity();
  /// True when the previous pose picked c_M_t over a solution with a lower reprojection error.
  bool chosen_by_previous = false;
};

/// The 3-D corners of a tag of black-square edge `tag_size_m` in ViSP's default tag frame, in
/// TagDetection's corner order: (-s/2,-s/2,0), (s/2,-s/2,0), (s/2,s/2,0), (-s/2,s/2,0).
std::array<vpPoint, 4> tag_corner_points(double tag_size_m);

/// Pose of a tag from its corners (ViSP pixel convention, TagDetection order).
///
/// Both solutions of the planar ambiguity come in closed form from OpenCV's IPPE (on corners
/// undistorted with `cam`'s kdu); the better one, and the other when it is a contender (when
/// `previous_c_M_t` is given, or its reprojection RMS is at most 2x + 0.5 px the better one's),
/// are refined by ViSP's vpPose::VIRTUAL_VS (vpPose::LAGRANGE is the fallback initialisation).
/// The best is the one with the lowest reprojection error; with `previous_c_M_t`, the solution
/// closest in rotation to it is chosen instead if its RMS is within that same margin.
///
/// @param[in] corners         the four corners, px
/// @param[in] cam             intrinsics, with or without distortion
/// @param[in] tag_size_m      edge of the black square, m (> 0)
/// @param[in] previous_c_M_t  optional pose of the same tag in the previous frame
/// @throws std::invalid_argument for a non-positive or non-finite tag size or intrinsics;
///         std::runtime_error when no pose exists (degenerate corners).
TagPose estimate_tag_pose(const std::array<vpImagePoint, 4>& corners,
                          const vpCameraParameters& cam, double tag_size_m,
                          const vpHomogeneousMatrix* previous_c_M_t = nullptr);

/// RMS distance, in px, between `pixels` and the projection (distortion kud applied) of
/// `points` (object frame) through c_M_o. Sizes must match.
double reprojection_rms_px(const std::vector<vpPoint>& points,
                           const std::vector<vpImagePoint>& pixels,
                           const vpHomogeneousMatrix& c_M_o, const vpCameraParameters& cam);

/// Rotation angle between two poses' orientations, rad (the theta of R_a^T R_b).
double rotation_distance_rad(const vpHomogeneousMatrix& a_M_x, const vpHomogeneousMatrix& a_M_y);

/// @throws std::invalid_argument unless px, py > 0 and all parameters are finite; names the
///         offending value.
void check_camera_parameters(const vpCameraParameters& cam);

}  // namespace vbc::perception
