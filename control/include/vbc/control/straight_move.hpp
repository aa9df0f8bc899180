#pragma once
/// @file
/// A straight Cartesian move of a frame x rigidly fixed to the flange (the TCP, the wrist
/// camera) toward a goal pose in the base frame: x's origin moves along the straight line at
/// SkillConfig::move_speed, slowing near the end at move_gain, while its orientation turns
/// toward the goal's at move_gain; the flange twist goes through the damped inverse Jacobian
/// and every command limit (speed, acceleration, joint positions). PickPlaceSkill's straight
/// moves and steering, and the policies' search for a fallen object, are this.

#include <optional>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>

#include "vbc/control/skill_config.hpp"

namespace vbc::control {

/// The arm as a straight move needs it. q_min and q_max may be empty (no joint-limit clamp).
struct StraightMoveArm {
  vpHomogeneousMatrix b_M_e;  ///< flange in the base frame
  vpMatrix e_J_e;             ///< flange Jacobian in the flange frame (6 x n)
  vpColVector q, q_min, q_max;
};

/// One tick of a straight move.
struct StraightMoveStep {
  vpColVector qdot;          ///< joint speeds within every limit
  double remaining_m = 0;    ///< x's origin to the goal's [m]
  double remaining_rad = 0;  ///< x's orientation to the goal's [rad]
};

/// The command moving `e_M_x` (x in the flange frame) toward `b_M_x_goal`, continuing from
/// `qdot_prev` (the command in force) within config's servo limits. std::nullopt when the
/// command would not be finite (a degenerate Jacobian or input).
std::optional<StraightMoveStep> straight_move_step(const SkillConfig& config, const StraightMoveArm& arm,
                                                   const vpHomogeneousMatrix& e_M_x,
                                                   const vpHomogeneousMatrix& b_M_x_goal,
                                                   const vpColVector& qdot_prev);

}  // namespace vbc::control
