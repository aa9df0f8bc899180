#pragma once
/// @file
/// The desired-pose helpers of the visual servo: the pi-about-z choice for a square tag, the
/// projection of the tag corners and the pose error used for convergence.

#include <array>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoint.h>

namespace vbc::control {

/// Rotation angle [rad] of a_M_b (the theta of its theta-u), in [0, pi].
double rotation_angle(const vpHomogeneousMatrix& a_M_b);

/// Of the desired tag pose `cd_M_t` and `cd_M_t` turned by pi about the tag's z axis (which a
/// square tag cannot tell apart), the one the camera reaches from `c_M_t` with the smaller
/// rotation: the angle of cd_M_t' * c_M_t^-1. `turned` (if given) says whether it is the
/// turned one. Ties keep `cd_M_t`.
vpHomogeneousMatrix closest_desired_pose(const vpHomogeneousMatrix& cd_M_t,
                                         const vpHomogeneousMatrix& c_M_t, bool* turned = nullptr);

/// The 3-D corners of a tag of black-square edge `tag_size` [m] in the tag frame, in ViSP's
/// order: (-s/2,-s/2,0), (s/2,-s/2,0), (s/2,s/2,0), (-s/2,s/2,0).
std::array<vpPoint, 4> tag_corners(double tag_size);

}  // namespace vbc::control
