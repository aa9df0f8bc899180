#pragma once
// vbc's simulated cell rebuilt in MuJoCo 2.2, for the physics peer benchmark
// (mujoco_peer_bench.cpp, issue 13): the same URDF arm under the same joint controller, the
// same table and objects, the same grasp weld. What is not the same (contact law, soft
// constraints, integrator) is listed in BENCHMARKS.md "### physics peer".

#include <array>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "vbc/sim/sim_config.hpp"

namespace vbc::bench {

/// MuJoCo's solver settings for the cell (defaults of MuJoCo 2.2.2, XMLreference), reported
/// next to its cost.
struct MujocoOptions {
  double timestep = 0.002;                     ///< [s]
  std::string integrator = "Euler";            ///< Euler | RK4 | implicit
  std::array<double, 2> solref = {0.02, 1.0};  ///< contacts and welds: time constant, damping
  std::array<double, 5> solimp = {0.9, 0.95, 0.001, 0.5, 2};
  /// The grasp welds' own settings (vbc's weld is a hard, projected constraint; MuJoCo's is
  /// soft: the default lets a held object sag).
  std::array<double, 2> weld_solref = {0.02, 1.0};
  std::array<double, 5> weld_solimp = {0.9, 0.95, 0.001, 0.5, 2};
};

/// The MJCF text of `cell`: the arm is the URDF as MuJoCo's own URDF parser converts it
/// (urdf_mjcf: mj_saveLastXML of that model), mounted at ArmConfig::w_M_b; the rest is added:
/// the table as a plane at z = 0, each object a free body with vbc's contact shape (a box of
/// sim::half_extents, as vbc's bricks; a sphere for spheres), mass and inertia, one disabled
/// weld per object from the TCP link, and the URDF's mimic joints as joint equalities.
std::string make_mjcf(const sim::SimConfig& cell, const std::string& urdf_mjcf,
                      const MujocoOptions& options);

/// MuJoCo's conversion of the URDF at `urdf_path` (arm links as bodies, visuals discarded:
/// vbc's arm collides with nothing either).
/// @throws std::runtime_error with MuJoCo's message.
std::string convert_urdf(const std::string& urdf_path);

/// Compiles MJCF text (through a temporary file: mj_loadXML reads files only).
/// @throws std::runtime_error with MuJoCo's message.
mjModel* load_mjcf(const std::string& mjcf);

/// The cell in MuJoCo, driven like sim::World: joint speed commands integrated into a
/// set-point, PD + gravity compensation (of the arm and of a held object) clamped to the URDF
/// efforts, and the grasp weld enabled by the same rule at the relative pose of that instant.
/// Not copyable; one thread.
class MujocoCell {
 public:
  MujocoCell(const sim::SimConfig& cell, const MujocoOptions& options);
  ~MujocoCell();
  MujocoCell(const MujocoCell&) = delete;
  MujocoCell& operator=(const MujocoCell&) = delete;

  /// As sim::ArmInterface::command: joint speeds [rad/s] and the gripper opening [m] (the
  /// opening clamped to the gripper's range; the speeds are not clamped to the URDF's).
  void command(const std::vector<double>& qdot, double opening);
  /// Advances whole timesteps to time() + dt, then checks the grasp and release rules.
  void step(double dt);
  double time() const { return data_->time; }
  long long steps() const { return steps_; }
  /// Active contacts at the last step.
  int contacts() const { return data_->ncon; }
  /// Position of the TCP link in the world [m] (after the last step's kinematics).
  std::array<double, 3> tcp_position() const;
  /// Arm joint positions [rad], root first.
  std::vector<double> arm_q() const;
  /// Position of object i's frame in the world [m].
  std::array<double, 3> object_position(std::size_t i) const;
  /// Index of the welded object, or -1.
  int grasped_object() const { return grasped_; }
  const mjModel& model() const { return *model_; }

 private:
  void control();
  double finger_des(double t) const;
  double width_across(std::size_t i) const;
  void update_grasp();

  sim::SimConfig cell_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  struct Joint {
    int dof = 0, qpos = 0;
    double lower = 0, upper = 0, effort = 0, kp = 0, kd = 0;
  };
  std::vector<Joint> arm_;
  Joint finger_;
  double finger_speed_ = 0.1;
  std::vector<int> arm_bodies_;  // bodies whose weight the controller compensates
  std::vector<int> object_bodies_, welds_;
  int tcp_body_ = -1;
  std::vector<double> q_ref_, qdot_des_, gravity_comp_;
  double t_ref_ = 0, finger_from_ = 0, finger_target_ = 0, gripper_cmd_ = 0;
  int grasped_ = -1;
  long long steps_ = 0;
};

}  // namespace vbc::bench
