#pragma once
/// @file
/// Tags lie flat: every tag of a vbc scene is printed on the table or on the top face of an
/// upright object. The scene camera sees a 30 mm tag from a metre away in about 17 px, where
/// the pose's tilt is poorly observed and IPPE's two solutions of the planar ambiguity can both
/// be wrong (measured: an expert approach to a can 0.2 m "above" a tag whose estimated normal
/// lay 96 degrees off the vertical, out of the arm's reach, sort3_variant seed 7). The scene
/// camera's estimates are therefore levelled: of the two solutions, the one whose normal is
/// nearer the world's up, turned about the tag centre to face straight up, keeping its yaw.
/// The position, which the camera observes well, is kept.

#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/perception/tag_pose.hpp"

namespace vbc::app {

/// @param[in] pose   the tag's pose estimate in a fixed camera
/// @param[in] w_M_c  the camera in the world (z up)
/// @returns w_M_t: at the estimated centre, z straight up, x along the projection on the
/// table plane of the chosen solution's x axis (its y axis turned, if x points up or down).
vpHomogeneousMatrix level_tag_pose(const perception::TagPose& pose, const vpHomogeneousMatrix& w_M_c);

}  // namespace vbc::app
