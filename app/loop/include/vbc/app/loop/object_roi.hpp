#pragma once
/// @file
/// The image region of an object: its bounding box (footprint circle by height, as sim gives
/// them) projected into a camera, clipped to the image. The same region the episode recorder
/// labels (frames.csv roi_*), so a model trained on recorded episodes sees the crops it knows.

#include <opencv2/core/types.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

/// @param[in] c_M_o  the object's pose in the camera
/// @returns the clipped box, empty when a corner of the box is behind the camera or it falls
/// outside the image.
cv::Rect project_object_box(const sim::ObjectConfig& object, const vpHomogeneousMatrix& c_M_o,
                            const vpCameraParameters& cam, const cv::Size& image_size);

}  // namespace vbc::app
