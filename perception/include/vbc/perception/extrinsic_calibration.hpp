#pragma once
/// @file
/// Extrinsics of a fixed camera: its pose w_M_s in the world (table) frame, from images of a
/// reference tag or board that defines the world frame, averaged with outliers rejected.

#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/perception/pose_statistics.hpp"

namespace vbc::perception {

struct ExtrinsicCalibrationResult {
  vpHomogeneousMatrix w_M_s;  ///< the camera in the world frame
  /// Spread of the per-image camera poses (inliers), and which images were kept.
  RobustPoseMean statistics;
};

/// @param[in] s_M_w  the world reference (tag or board) seen by the fixed camera, per image
/// @throws std::runtime_error when no image is given, or when fewer than half the images agree.
ExtrinsicCalibrationResult calibrate_extrinsics(const std::vector<vpHomogeneousMatrix>& s_M_w);

}  // namespace vbc::perception
