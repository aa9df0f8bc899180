#pragma once
/// @file
/// Where an object that fell from the gripper lies when the scene camera cannot read its tag (a
/// can on its side, its tag on an end toward the arm): the part of the scene camera's view that
/// changed since a reference image and that nothing known explains. The reference is taken at
/// the episode's start, the arm at home; a policy compares with it when the arm is home again,
/// so that the arm is where it was and what changed is the objects: each picked object's start,
/// the bins' contents, and the fallen object. The first two are known (footprints); the largest
/// changed region outside them is where the wrist camera looks (FallenObjectSearch).

#include <array>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpTranslationVector.h>

#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

struct SceneChangeConfig {
  int threshold = 40;     ///< grey-level difference that counts as a change (pixel noise: a few)
  int min_area_px = 60;   ///< smaller changed regions are noise or a tag's flicker [pixels]
  int open_px = 3;        ///< morphological opening of the change mask, side [pixels]
};

/// A box on the table whose changes are explained (a bin, an object's start or where a known
/// object is now), in the world: its image is taken out of the changes before they are grouped
/// into regions, so that a fallen object beside it is not merged with it.
struct Footprint {
  vpHomogeneousMatrix w_M_f;  ///< the box's centre and axes
  std::array<double, 3> half_extents{0, 0, 0};  ///< [m]
};

/// A bin's footprint: its walls 5 mm out, from the table to their top; `w_M_k` its centre.
Footprint bin_footprint(const sim::BinConfig& bin, const vpHomogeneousMatrix& w_M_k);
/// An object's where it stands or lies (its centre at `w_centre`'s x and y, any yaw): a square of
/// its half diagonal plus 1 cm, from the table up to its largest size.
Footprint object_footprint(const sim::ObjectConfig& object, const vpTranslationVector& w_centre);

/// The point on the table plane z = `height` (world) seen at the centroid of the largest
/// region where `now` differs from `reference` (both BGR or grey, of one size, from the camera
/// `cam` at `w_M_c`) outside every footprint's image, whose point lies at most `farthest` from
/// the camera, horizontally; std::nullopt when there is none (or the images differ in size).
/// `farthest` keeps out the arm: it stands up from its base, so its pixels' table points lie
/// beyond the base, seen from the camera (the arm is home in both images, but not to the pixel).
std::optional<vpTranslationVector> locate_unexplained_change(const cv::Mat& reference, const cv::Mat& now,
                                                             const vpCameraParameters& cam,
                                                             const vpHomogeneousMatrix& w_M_c, double height,
                                                             const std::vector<Footprint>& explained,
                                                             double farthest, const SceneChangeConfig& config = {});

/// Where a fallen object of `shape` may lie, as a tour's centre: locate_unexplained_change on
/// the plane of its smallest half size (the centre of a lying object's image), nothing farther
/// from the camera than 5 cm short of the arm base `w_M_b` counted; the point on the table
/// (world z = 0) in the base frame.
std::optional<vpTranslationVector> fallen_object_by_change(const cv::Mat& reference, const cv::Mat& now,
                                                           const vpCameraParameters& cam,
                                                           const vpHomogeneousMatrix& w_M_c,
                                                           const vpHomogeneousMatrix& w_M_b,
                                                           const sim::ObjectConfig& shape,
                                                           const std::vector<Footprint>& explained);

/// The point on the plane z = `height` (world) seen at pixel (u, v); std::nullopt when the ray
/// does not reach it (parallel, or behind the camera).
std::optional<vpTranslationVector> table_point_at_pixel(double u, double v, const vpCameraParameters& cam,
                                                        const vpHomogeneousMatrix& w_M_c, double height);

}  // namespace vbc::app
