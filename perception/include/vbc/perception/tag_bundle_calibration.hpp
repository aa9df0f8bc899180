#pragma once
/// @file
/// Tag bundle calibration: the rigid poses of several tags on one object or board, in the frame
/// of a master tag, from images that see several of them at once, jointly refined over all
/// images (bundle adjustment of the tag poses and the camera poses on the corner reprojection).

#include <map>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/perception/tag_detector.hpp"

namespace vbc::perception {

struct TagBundleResult {
  int master_id = 0;
  /// Pose of every tag in the master tag's frame (the master's is the identity).
  std::map<int, vpHomogeneousMatrix> m_M_t;
  /// Images in which each tag was used.
  std::map<int, int> views_per_tag;
  /// Camera pose (master tag in the camera) per used image, in input order (images without the
  /// bundle are skipped).
  std::vector<vpHomogeneousMatrix> c_M_m;
  double initial_rms_px = 0;  ///< corner reprojection before refinement
  double rms_px = 0;          ///< after
};

/// Calibrates the bundle of tags (all of black-square edge `tag_size_m`) seen in `detections`
/// (one vector per image) by the camera `cam`.
/// Tags are chained to the master through images that see both: a tag need not be seen with
/// the master itself.
/// @throws std::runtime_error if the master is never seen, a tag cannot be chained to it,
/// or fewer than 2 tags are seen.
TagBundleResult calibrate_tag_bundle(const std::vector<std::vector<TagDetection>>& detections,
                                     const vpCameraParameters& cam, double tag_size_m,
                                     int master_id);

}  // namespace vbc::perception
