#pragma once
/// @file
/// The arm as the controller sees it: joint state, limits, kinematics and one command entry
/// point. The Simbody arm implements it; a real arm's driver can implement the same class,
/// so control code written against it runs unchanged on hardware.

#include <cstddef>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>

namespace vbc::sim {

/// Per-joint limits of the arm (the revolute arm joints only, not the gripper), from the URDF.
struct JointLimits {
  vpColVector q_min;       ///< lower position limit per joint [rad]
  vpColVector q_max;       ///< upper position limit per joint [rad]
  vpColVector qdot_max;    ///< speed limit per joint [rad/s] (symmetric)
  vpColVector torque_max;  ///< effort limit per joint [N m] (symmetric)
};

/// What command() did with a request. Returned, never thrown: it is called inside a tick.
enum class CommandStatus {
  kOk,        ///< applied as given
  kClamped,   ///< applied after clamping to the speed limits or the gripper range
  kRejected,  ///< not applied (wrong size, NaN); the previous command stays in force
};

/// The arm of a pick-and-place cell: n revolute joints ending in a flange `e`, a parallel
/// gripper on the flange and a camera `c` rigidly mounted on it.
///
/// Frames: `b` the arm base, `e` the flange, `c` the wrist camera (ViSP convention: x right,
/// y down, z along the optical axis). Twists are ViSP's [v; w]. Units SI.
/// All getters return the state at the time of the last completed step.
class ArmInterface {
 public:
  virtual ~ArmInterface();

  /// Number of arm joints n (6 for the bundled arm); sizes of q(), qdot(), e_J_e() columns.
  virtual std::size_t dof() const = 0;
  /// Joint positions [rad], size n.
  virtual vpColVector q() const = 0;
  /// Joint velocities [rad/s], size n.
  virtual vpColVector qdot() const = 0;
  /// Position, speed and effort limits of the n joints.
  virtual const JointLimits& limits() const = 0;

  /// Pose of the flange in the base frame at q().
  virtual vpHomogeneousMatrix b_M_e() const = 0;
  /// Flange Jacobian at q(): 6 x n, rows [v; w] of the flange twist expressed in `e`, so
  /// that e_v_e = e_J_e() * qdot (ViSP's vpRobot::get_eJe convention).
  virtual vpMatrix e_J_e() const = 0;
  /// Pose of the wrist camera in the flange frame (constant, from the URDF / hand-eye).
  virtual vpHomogeneousMatrix e_M_c() const = 0;

  /// Distance between the finger pads [m].
  virtual double gripper_opening() const = 0;
  /// Widest opening between the finger pads [m].
  virtual double gripper_max_opening() const = 0;
  /// True while the gripper holds an object (in simulation: while the grasp weld is on; on
  /// a real gripper: its object-detected flag).
  virtual bool holding() const = 0;

  /// Commands joint velocities `qdot` [rad/s] (size n) and the gripper opening `gripper` [m]
  /// between the pads; both hold until the next call. Speeds beyond qdot_max and openings
  /// outside [0, gripper_max_opening()] are clamped (kClamped); a wrong size or a non-finite
  /// value is rejected (kRejected) and the previous command stays in force.
  virtual CommandStatus command(const vpColVector& qdot, double gripper) = 0;
};

}  // namespace vbc::sim
