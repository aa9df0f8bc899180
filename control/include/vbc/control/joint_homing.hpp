#pragma once
/// @file
/// Returning the arm to a joint posture (its start posture) between two pick-and-places.
/// Steering from a bin straight to the next object by the visual servo alone can fold the
/// arm into a posture from which the next approach stalls (BENCHMARKS.md, the expert); going
/// back in joint space first gives every object the same starting posture. A proportional
/// controller in joint space, through the same velocity and acceleration limits as the servo
/// (command_limits.hpp).

#include <optional>

#include <visp3/core/vpColVector.h>

namespace vbc::control {

struct JointHomingConfig {
  double gain = 3.0;         ///< qdot = gain * (q_home - q) [1/s]
  double tolerance = 0.05;   ///< home when every joint is this close [rad]

  /// @throws std::invalid_argument "JointHomingConfig::<field> = <v>. Violated constraint: ..."
  void validate() const;
};

class JointHoming {
 public:
  /// @param max_velocity, max_acceleration the limits of every command [rad/s], [rad/s^2]
  /// (the skill's servo.max_joint_velocity and max_joint_acceleration)
  /// @throws std::invalid_argument for an invalid config or a limit that is not > 0
  JointHoming(JointHomingConfig config, double max_velocity, double max_acceleration);

  /// The posture to return to (the arm's q at the start of an episode).
  void set_home(const vpColVector& q_home) { home_ = q_home; }
  bool has_home() const { return home_.size() > 0; }
  /// Starts a return; `qdot` is the arm's current joint velocity (the first command's
  /// acceleration is limited from it). Without a home, nothing starts.
  void start(const vpColVector& qdot);
  /// Whether a return is under way.
  bool active() const { return active_; }
  /// One control tick at joint position `q` (the size of the home) and period [s]: the joint
  /// velocity command, or nullopt once every joint is within tolerance (the return is over;
  /// also for a q of another size).
  std::optional<vpColVector> tick(const vpColVector& q, double period);

 private:
  JointHomingConfig config_;
  double max_velocity_, max_acceleration_;
  vpColVector home_, previous_;
  bool active_ = false;
};

}  // namespace vbc::control
