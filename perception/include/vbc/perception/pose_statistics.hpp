#pragma once
/// @file
/// Statistics over repeated measurements of one rigid pose: the mean (translation mean,
/// chordal L2 rotation mean), a robust version with outlier rejection, and the spread.

#include <cmath>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>

namespace vbc::perception {

/// Mean of poses: arithmetic mean of translations, and the rotation closest (Frobenius) to
/// the mean rotation matrix (the chordal L2 mean). @throws std::invalid_argument if empty.
vpHomogeneousMatrix mean_pose(const std::vector<vpHomogeneousMatrix>& poses);

struct RobustPoseMean {
  vpHomogeneousMatrix mean;            ///< over the inliers
  std::vector<bool> inlier;            ///< per input pose
  std::size_t inlier_count = 0;
  double translation_std_m = 0;        ///< RMS distance of inlier translations to the mean
  double rotation_std_rad = 0;         ///< RMS rotation angle of inliers to the mean
  std::vector<double> translation_error_m;  ///< per input pose, to the mean
  std::vector<double> rotation_error_rad;   ///< per input pose, to the mean
};

/// Gates of robust_mean_pose(): a pose is an outlier when its translation or rotation distance
/// to the medoid-seeded mean exceeds k times the median distance, clamped to [min, max].
struct OutlierGates {
  double k = 3.0;
  double min_translation_m = 0.002;  ///< near-identical inputs keep all
  double min_rotation_rad = 0.0035;
  double max_translation_m = INFINITY;  ///< beyond this a pose never agrees
  double max_rotation_rad = INFINITY;
};

/// Mean with outliers rejected by `gates`. @throws std::invalid_argument if empty.
RobustPoseMean robust_mean_pose(const std::vector<vpHomogeneousMatrix>& poses,
                                const OutlierGates& gates = {});

}  // namespace vbc::perception
