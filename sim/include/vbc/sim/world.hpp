#pragma once
/// @file
/// The simulated cell: the URDF arm under PD + gravity-compensation joint control, a table,
/// free objects resting by compliant contact, bins, tags, and the grasp weld. Simbody stays
/// behind a private implementation.

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/sim/arm_interface.hpp"
#include "vbc/sim/sim_config.hpp"
#include "vbc/sim/visual.hpp"

namespace vbc::sim {

/// A tag placed in the world (ViSP's tag frame t: x right, y up as printed, z out of the face).
struct TagPlacement {
  TagConfig tag;
  vpHomogeneousMatrix w_M_t;
};

/// World::step() took SimConfig::max_steps_per_call integrator steps without reaching its end
/// time: the simulation is stuck (the caller ends the episode as failed).
class SimulationStalled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The simulated cell.
///
/// Inputs: the arm command (through arm().command()), step(dt). Outputs: the arm state (the
/// ArmInterface), object and tag poses, visuals for the renderer. Frames: w world (table top,
/// z up), b arm base, e flange, c wrist camera, o object, k bin. Not copyable; one thread.
///
/// Joint control: tau = Kp (q_des - q) + Kd (qdot_des - qdot) + g(q) (gravity of the arm
/// and of a grasped payload), clamped to the URDF efforts, with q_des = q_ref + qdot_des (t -
/// t_ref) integrated from the commanded speeds and kept inside the joint limits.
///
/// Grasp criterion: when the commanded opening is below the object's width across the pads,
/// the object centre lies between the pads (within GraspConfig::max_center_offset of the TCP
/// across and along the pads, max_depth_offset along the approach axis) and the pads are
/// closed on it (opening <= width + close_tolerance), a weld between the TCP and the object
/// at their relative pose of that instant is enabled (no snap). A commanded opening above
/// width + release_margin disables it; the object then falls under gravity and settles. A
/// load beyond what the pads' friction holds (GraspConfig::limit_load) breaks it as a slip.
class World {
 public:
  /// Builds the cell. @throws std::invalid_argument for an invalid config (SimConfig::validate),
  /// a malformed URDF (naming the file, link/joint and value), or a bin or object beyond the
  /// reach of the arm.
  explicit World(SimConfig config);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const SimConfig& config() const;

  /// The arm (also the interface a controller drives).
  ArmInterface& arm();
  const ArmInterface& arm() const;

  /// Advances the simulation by `dt` seconds (> 0) holding the current command; checks the
  /// grasp, release and sleep criteria every SimConfig::event_period.
  /// @throws SimulationStalled after SimConfig::max_steps_per_call integrator steps;
  /// std::runtime_error if the integrator fails.
  void step(double dt);
  /// Simulated time [s].
  double time() const;

  /// Teleports the arm to `q` at rest (and the set-point with it); for set-up and tests.
  /// @throws std::invalid_argument for a wrong size.
  void set_arm_configuration(const vpColVector& q);

  /// Poses of frames in the world.
  vpHomogeneousMatrix w_M_b() const;
  vpHomogeneousMatrix w_M_e() const;
  vpHomogeneousMatrix w_M_c() const;
  vpHomogeneousMatrix w_M_tcp() const;
  /// Reach of the arm: the longest distance from the shoulder axis to the TCP [m].
  double reach() const;

  std::size_t object_count() const;
  vpHomogeneousMatrix w_M_o(std::size_t i) const;
  /// Linear [m/s] and angular [rad/s] speed of object i.
  double object_speed(std::size_t i) const;
  double object_angular_speed(std::size_t i) const;
  /// True while object i rests locked in place (SimConfig::sleep_resting_objects).
  bool object_asleep(std::size_t i) const;
  /// Index of the object held by the grasp weld, or -1.
  int grasped_object() const;
  /// Breaks the grasp now, as a slipping gripper would (fault injection): the object falls,
  /// and is not grasped again until the gripper has opened wider than it.
  void slip_grasp();
  /// Grasps broken so far because the held object's load exceeded what the pads hold
  /// (GraspConfig::limit_load); the object is let go as by slip_grasp().
  int grasps_overloaded() const;
  /// Width of object i across the pads at the current relative orientation [m].
  double object_width_across_pads(std::size_t i) const;

  /// Every tag in the scene (reference tag, objects, bins) at its current pose.
  std::vector<TagPlacement> tags() const;
  /// Everything to draw, at the current state (arm, table, objects, bins, tags).
  std::vector<Visual> visuals() const;

  /// Integrator statistics: steps taken since construction.
  long long integrator_steps() const;

  struct Impl;  ///< opaque (Simbody lives there)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbc::sim
