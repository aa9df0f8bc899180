#pragma once
/// @file
/// The limits every joint-velocity command of vbc goes through, as pure functions: speed
/// saturation, acceleration limiting, joint-position clamping and the safe stop. VisualServo
/// applies them in this order each tick; they are public so that tests and other
/// controllers use the same rules.

#include <visp3/core/vpColVector.h>

namespace vbc::control {

/// Scales `qdot` uniformly (keeping its direction) so that |qdot_i| <= max_velocity for
/// every i. Returns true when it had to scale.
bool saturate_velocity(vpColVector& qdot, double max_velocity);

/// Scales the change qdot - previous uniformly so that no joint changes by more than
/// max_acceleration * period. `previous` of another size counts as zero. Returns true when
/// it had to scale.
bool limit_acceleration(vpColVector& qdot, const vpColVector& previous, double max_acceleration,
                        double period);

/// Joint-position limits for clamp_to_joint_limits().
struct JointClamp {
  double margin = 0.01;            ///< keep this far from each limit [rad]
  double max_velocity = 1.0;       ///< [rad/s]
  double max_acceleration = 4.0;   ///< [rad/s^2], sets the braking distance
  double period = 0.04;            ///< [s]
};

/// Clamps each joint's speed so that one period at that speed stays inside
/// [q_min + margin, q_max - margin] and the joint can still brake to a stop before the bound
/// at max_acceleration (|qdot_i| <= sqrt(2 a d)); a joint already outside is driven back at
/// no more than max_velocity. Sizes must agree (q, q_min, q_max, qdot). Returns true when a
/// joint was clamped.
bool clamp_to_joint_limits(vpColVector& qdot, const vpColVector& q, const vpColVector& q_min,
                           const vpColVector& q_max, const JointClamp& clamp);

/// The safe-stop command one period after `previous`: `previous` scaled toward zero by at most
/// max_acceleration * period per joint; zero once within that step.
vpColVector braking_command(const vpColVector& previous, double max_acceleration, double period);

}  // namespace vbc::control
