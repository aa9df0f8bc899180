#pragma once
/// @file
/// The image region of an object.
///
/// project_object_window: the class-agnostic crop the CNN sees (recorded as frames.csv roi_*
/// by the episode recorder, and cut the same way by the learned policy and on recorded video):
/// a fixed metric box around the centre of the object's tag, projected with the camera pose.
/// It depends on where the tag is, never on the class being tested, and it is tall enough to
/// hold the gripper above the object, so the action head sees the gripper and the object
/// together.
///
/// project_object_box: the object's own bounding box (footprint circle by height, as sim
/// gives them), for drawing.

#include <optional>
#include <string>

#include <opencv2/core/types.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

/// The metric box of project_object_window, in the world's axes (z up) around the tag centre.
/// The default (ROI kind "object_window") moves with the tag; table_window() stands on the
/// table under it.
struct ObjectWindow {
  double half_width = 0.075;  ///< along world x and y [m]
  double below = 0.06;        ///< down from the tag centre (to the table under any object) [m]
  double above = 0.11;        ///< up from the tag centre (the gripper over the object) [m]
  /// true: `below` and `above` are heights under and over the table top (the world's z = 0)
  /// instead of offsets from the tag, so the box follows the object across the table but not
  /// up: a lifted object rises in it, as the gripper descends into it.
  bool from_table = false;
};

/// The window of ROI kind "table_window": from 2 cm under the table top to 34 cm over it, so
/// that it holds the gripper at the end of approach (SkillConfig::approach_height, 20 cm over a
/// tag up to 12 cm high), the lift (10 cm) and the retreat from a bin.
ObjectWindow table_window();

/// The window of a model's or dataset's ROI kind (policy::DatasetInfo::roi): object_window,
/// table_window; nullopt for object_box (the object's own box, no window).
std::optional<ObjectWindow> window_of_roi(const std::string& roi);

/// @param[in] c_M_w  the world in the camera
/// @param[in] w_p_tag  the centre of the object's tag in the world (x, y, z) [m]
/// @returns the clipped box, empty when a corner is behind the camera or it falls outside.
cv::Rect project_object_window(const vpHomogeneousMatrix& c_M_w, const vpTranslationVector& w_p_tag,
                               const vpCameraParameters& cam, const cv::Size& image_size,
                               const ObjectWindow& window = {});

/// The same window for a tag seen in a camera at c_M_tag: in the world's axes when the world's
/// pose in the camera (c_M_w) is known, else in the tag's own axes (its z out of the face, up
/// for a tag on an object's top; a from_table window's heights then count from the tag).
cv::Rect project_tag_window(const std::optional<vpHomogeneousMatrix>& c_M_w, const vpHomogeneousMatrix& c_M_tag,
                            const vpCameraParameters& cam, const cv::Size& image_size,
                            const ObjectWindow& window = {});

/// @param[in] c_M_o  the object's pose in the camera
/// @returns the clipped box, empty when a corner of the box is behind the camera or it falls
/// outside the image.
cv::Rect project_object_box(const sim::ObjectConfig& object, const vpHomogeneousMatrix& c_M_o,
                            const vpCameraParameters& cam, const cv::Size& image_size);

/// The tag's square of side `tag_size` at c_M_t (its pose in the camera): the clipped box,
/// empty when a corner is behind the camera or it falls outside the image.
cv::Rect project_tag_box(const vpHomogeneousMatrix& c_M_t, double tag_size, const vpCameraParameters& cam,
                         const cv::Size& image_size);

}  // namespace vbc::app
