#include "vbc/control/straight_move.hpp"

#include <algorithm>
#include <cmath>

#include <visp3/core/vpThetaUVector.h>

#include "vbc/control/command_limits.hpp"
#include "vbc/control/damped_inverse.hpp"

namespace vbc::control {

std::optional<StraightMoveStep> straight_move_step(const SkillConfig& config, const StraightMoveArm& arm,
                                                   const vpHomogeneousMatrix& e_M_x,
                                                   const vpHomogeneousMatrix& b_M_x_goal,
                                                   const vpColVector& qdot_prev) {
  StraightMoveStep step;
  const vpHomogeneousMatrix b_M_x = arm.b_M_e * e_M_x;
  const vpTranslationVector err = b_M_x_goal.getTranslationVector() - b_M_x.getTranslationVector();
  const double dist = err.frobeniusNorm();
  step.remaining_m = dist;
  // x's twist in the base frame: toward the goal at move_speed, slowing near it, and turning
  // toward the goal's orientation at move_gain.
  const double speed = std::min(config.move_speed, config.move_gain * dist);
  vpColVector v_b(3, 0.0);
  if (dist > 0) {
    for (unsigned int i = 0; i < 3; ++i) v_b[i] = err[i] / dist * speed;
  }
  const vpThetaUVector tu(b_M_x.getRotationMatrix().t() * b_M_x_goal.getRotationMatrix());
  step.remaining_rad = std::sqrt(tu.sumSquare());
  const vpColVector w_x = config.move_gain * vpColVector(tu);
  const vpColVector w_b = vpMatrix(b_M_x.getRotationMatrix()) * w_x;
  // Flange twist: v_e = v_x + w x (p_e - p_x), then in the flange frame.
  const vpTranslationVector d = arm.b_M_e.getTranslationVector() - b_M_x.getTranslationVector();
  vpColVector v_e_b(3);
  v_e_b[0] = v_b[0] + w_b[1] * d[2] - w_b[2] * d[1];
  v_e_b[1] = v_b[1] + w_b[2] * d[0] - w_b[0] * d[2];
  v_e_b[2] = v_b[2] + w_b[0] * d[1] - w_b[1] * d[0];
  const vpMatrix e_R_b = vpMatrix(arm.b_M_e.getRotationMatrix().t());
  vpColVector e_v_e(6);
  e_v_e.insert(0, e_R_b * v_e_b);
  e_v_e.insert(3, e_R_b * w_b);
  const DampedInverse inv = damped_pseudo_inverse(arm.e_J_e, config.servo.singular_threshold,
                                                  config.servo.max_damping);
  vpColVector qdot = inv.inverse * e_v_e;
  saturate_velocity(qdot, config.servo.max_joint_velocity);
  limit_acceleration(qdot, qdot_prev, config.servo.max_joint_acceleration, config.servo.period);
  if (arm.q_min.size() > 0) {
    JointClamp clamp;
    clamp.margin = config.servo.joint_limit_margin;
    clamp.max_velocity = config.servo.max_joint_velocity;
    clamp.max_acceleration = config.servo.max_joint_acceleration;
    clamp.period = config.servo.period;
    clamp_to_joint_limits(qdot, arm.q, arm.q_min, arm.q_max, clamp);
  }
  for (unsigned int i = 0; i < qdot.size(); ++i) {
    if (!(std::fabs(qdot[i]) < 1e6)) return std::nullopt;  // also NaN
  }
  step.qdot = qdot;
  return step;
}

}  // namespace vbc::control
