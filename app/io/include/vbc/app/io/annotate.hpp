#pragma once
/// @file
/// Drawing on annotated frames: tag outlines, ids and pose axes, labels at a projected point.
/// Colours: a detected tag green, a tracked one amber; axes x red, y green, z blue.

#include <string>

#include <opencv2/core.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>

#include "vbc/perception/tag_tracker.hpp"

namespace vbc::app {

/// The pixel of point (x, y, z) of frame x, posed c_M_x in the camera.
cv::Point2d project_point(const vpCameraParameters& cam, const vpHomogeneousMatrix& c_M_x, double x,
                          double y, double z);
cv::Point to_cv(const vpImagePoint& p);
/// Line thickness for an image of this width.
int line_thickness(const cv::Mat& image);
/// The axes of frame x, `length` m long (nothing when x is behind the camera).
void draw_axes(cv::Mat& image, const vpCameraParameters& cam, const vpHomogeneousMatrix& c_M_x,
               double length, int thickness);
/// A tag's outline (corner 0 marked), its id, and its axes when it has a pose, a camera and a
/// size (size_m <= 0: no axes).
void draw_tag(cv::Mat& image, const perception::TrackedTag& tag, const vpCameraParameters* cam,
              double size_m, int thickness);
/// Text with its top-left at `at`, on a dark box so it reads on any background.
void draw_label(cv::Mat& image, const std::string& text, cv::Point at, const cv::Scalar& colour,
                int thickness);

}  // namespace vbc::app
