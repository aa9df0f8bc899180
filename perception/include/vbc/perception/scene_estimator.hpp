#pragma once
/// @file
/// Object and bin poses from tag observations: tags on one rigid item fuse into one pose, and
/// a world reference tag (or a calibrated camera pose) gives every item's pose in the world.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>

#include "vbc/perception/scene_registry.hpp"
#include "vbc/perception/tag_family.hpp"

namespace vbc::perception {

/// One tag seen (or tracked) in a frame, with its pose.
struct TagObservation {
  TagFamily family = TagFamily::k36h11;
  int id = 0;
  /// Corners, ViSP pixel convention, TagDetection order.
  std::array<vpImagePoint, 4> corners;
  /// Pose of the tag in the camera (from estimate_tag_pose or the tracker).
  vpHomogeneousMatrix c_M_t;
  double reprojection_rms_px = 0.0;
  /// True when the corners come from tracking rather than a detection in this frame.
  bool tracked = false;
};

/// Pose of one registry item in a frame.
struct ItemEstimate {
  std::string name;
  SceneItemKind kind = SceneItemKind::kObject;
  std::string class_name;
  /// Pose of the item in the camera.
  vpHomogeneousMatrix c_M_o;
  /// Pose of the item in the world, when the world reference is known in this frame.
  std::optional<vpHomogeneousMatrix> w_M_o;
  /// Ids of the tags that contributed.
  std::vector<int> tag_ids;
  /// RMS reprojection error of all contributing corners through c_M_o, px.
  double reprojection_rms_px = 0.0;
  /// True when every contributing tag was tracked, none detected.
  bool tracked = false;
};

/// Every item seen in a frame.
struct SceneEstimate {
  std::vector<ItemEstimate> items;
  /// Pose of the world in the camera: from the world tag when seen, else the calibrated one.
  std::optional<vpHomogeneousMatrix> c_M_w;
  /// True when c_M_w comes from the world tag seen in this frame.
  bool world_tag_seen = false;
};

/// Fuses tag observations into item poses.
///
/// An item seen through one tag gets c_M_o = c_M_t * t_M_o. Through several, vpPose's virtual
/// visual servoing refines c_M_o over all their corners at once (initialised from the tag with
/// the lowest reprojection error), so every corner weighs equally. Tags not in the registry and
/// tags of other families are ignored.
class SceneEstimator {
 public:
  /// @param[in] registry  validated here
  /// @param[in] cam       intrinsics (distortion applied as in estimate_tag_pose)
  /// @param[in] c_M_w     calibrated pose of the world in this (fixed) camera, e.g. s_M_w; used
  ///                      when the world tag is not seen
  /// @throws std::invalid_argument for an invalid registry or camera.
  SceneEstimator(SceneRegistry registry, const vpCameraParameters& cam,
                 std::optional<vpHomogeneousMatrix> c_M_w = std::nullopt);

  SceneEstimate estimate(const std::vector<TagObservation>& tags) const;

  const SceneRegistry& registry() const { return registry_; }

 private:
  SceneRegistry registry_;
  vpCameraParameters cam_;
  std::optional<vpHomogeneousMatrix> calibrated_c_M_w_;
};

}  // namespace vbc::perception
