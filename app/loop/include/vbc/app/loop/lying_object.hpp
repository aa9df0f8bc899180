#pragma once
/// @file
/// An object that lies on its side, its tag on a vertical face: a box or a can that fell from
/// the gripper (`--faults slip`) and tipped over, or a pen that rolled about its length. The
/// skill grasps from above by the tag on an object's top, which such an object no longer shows;
/// its top is a side, grasped blind from the scene camera's estimate (SkillTask::blind).
///
/// The scene camera sees the tag's centre well and its normal poorly (flat_tag.hpp). The
/// centre's height above the table tells lying from upright: an upright object's tag is at its
/// full height, a lying one's at half its width. The normal, of the two solutions of the
/// planar ambiguity the one nearer the horizontal, gives the direction it lies in.

#include <array>
#include <optional>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpTranslationVector.h>

#include "vbc/control/pick_place_skill.hpp"
#include "vbc/perception/tag_pose.hpp"
#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

/// Where to grasp a lying object from above.
struct LyingGrasp {
  /// A virtual tag on the object's top, in the world: above its centre, z up, x along the axis
  /// the pads close on (across a can's diameter; along a box's tag normal, across its faces).
  vpHomogeneousMatrix w_M_top;
  double top_above_centre = 0;  ///< [m]
  /// Half sizes of the object along the virtual tag's x, y, z once grasped [m].
  std::array<double, 3> half_extents{0, 0, 0};
};

/// @param object  its class data (shape and size)
/// @param pose    the scene camera's estimate of its tag, both solutions
/// @param w_M_c   the scene camera in the world (z up, the table top at z = 0)
/// @returns the grasp of a box, a cylinder or a pen whose tag's centre lies nearer the height
/// of a lying one's (a pen: rolled a quarter turn) than an upright one's and whose chosen
/// normal is within 45 degrees of the horizontal; std::nullopt otherwise (upright, unsure, or a
/// sphere, which has no other side to lie on).
std::optional<LyingGrasp> lying_grasp(const sim::ObjectConfig& object, const perception::TagPose& pose,
                                      const vpHomogeneousMatrix& w_M_c);

/// The grasp of a fallen object no camera read the tag of, at `w_point` on the table (world)
/// where the scene changed (scene_change.hpp), the pads closing along `yaw` [rad] about the
/// world z. Its tag most likely faces the table: a can stands on its end, a box lies on one of
/// its larger sides, a sphere rests anyhow; any yaw grasps them where their sizes across fit
/// between the open pads (a cube, sort3's can). std::nullopt for a pen: it lies along an axis the pads must
/// close across, and a change in the scene camera's view does not tell it.
std::optional<LyingGrasp> unseen_grasp(const sim::ObjectConfig& object, const vpTranslationVector& w_point,
                                       double yaw);

/// The yaw [rad, about the world z] for unseen_grasp() at `w_point`: along the outer face of the
/// nearest bin wall when it is within `near_wall` (a fallen object beside or leaning on a wall:
/// pads closing across the wall would land one on it), else along the line from the arm's base
/// `w_base` (the arm reaches it without turning its wrist far). `w_M_bins[i]` is the centre of
/// `bins[i]`.
double unseen_grasp_yaw(const vpTranslationVector& w_point, const vpTranslationVector& w_base,
                        const std::vector<sim::BinConfig>& bins, const std::vector<vpHomogeneousMatrix>& w_M_bins,
                        double near_wall = 0.05);

/// pick_place_task() for a lying object: blind, the pads around its centre across
/// LyingGrasp's x, set down 1 cm above the bin floor on the side it lies on.
control::SkillTask lying_pick_place_task(const LyingGrasp& grasp, const sim::BinConfig& bin,
                                         const vpHomogeneousMatrix& k_M_slot);

}  // namespace vbc::app
