#pragma once
/// @file
/// The `scripted` policy: a pick-and-place expert that reads ground-truth poses. For each
/// object in turn: above it, aligned with its grasp axis; down; close; lift; over a free slot
/// of the bin of its class; down; open; up. Motions are damped-least-squares inverse
/// kinematics on the arm interface (resolved rate: qdot = J^T (J J^T + l^2 I)^-1 e_v, with
/// J = e_J_e and e_v the flange's pose error to the waypoint), speed-limited per axis and per
/// joint. A failed grasp is retried from above (twice).

#include <string>
#include <vector>

#include "vbc/app/loop/episode_runner.hpp"

namespace vbc::app {

/// Tuning of the scripted policy (defaults measured on sort3).
struct ScriptedPolicyConfig {
  double gain = 3.0;               ///< pose error to twist [1/s]
  double max_speed = 0.25;         ///< TCP speed limit [m/s]
  double max_angular_speed = 1.2;  ///< [rad/s]
  double damping = 0.01;           ///< DLS damping l (J J^T + l^2 I)
  double travel_height = 0.15;     ///< TCP height above the table for transport [m]
  double approach_height = 0.08;   ///< above the object's top before descending [m]
  double fine_tolerance = 1.5e-3;  ///< waypoint reached (grasp, place) [m]
  double coarse_tolerance = 6e-3;  ///< waypoint reached (travel) [m]
  double waypoint_timeout = 6.0;   ///< give up a waypoint after this [s]
  int grasp_retries = 2;
};

/// Ground-truth pick-and-place expert (see the file comment).
class ScriptedPolicy : public Policy {
 public:
  explicit ScriptedPolicy(ScriptedPolicyConfig config = {});
  std::string name() const override { return "scripted"; }
  bool uses_ground_truth() const override { return true; }
  bool uses_images() const override { return false; }
  std::vector<std::string> uses() const override {
    return {"ground truth: object and bin poses, classes", "arm state and kinematics"};
  }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  Action act(const Observation& obs) override;

  /// Damped-least-squares joint velocities moving the flange from b_M_e toward b_M_ed at
  /// most at the configured speeds (also used by tests).
  vpColVector dls_step(const sim::ArmInterface& arm, const vpHomogeneousMatrix& b_M_ed,
                       double* position_error, double* rotation_error) const;

 private:
  struct Waypoint {
    vpHomogeneousMatrix w_M_tcp;
    double gripper = 0.08;
    std::string phase;
    bool fine = false;
    enum class Wait { kReach, kHolding, kReleased } wait = Wait::kReach;
    double dwell = 0;  ///< extra time after the condition [s]
  };
  void plan_object(const Observation& obs);
  void plan_home(const Observation& obs);

  ScriptedPolicyConfig config_;
  const Scenario* scenario_ = nullptr;
  std::size_t next_object_ = 0;
  int retries_ = 0;
  std::vector<int> slot_of_;      // slot index of each object in its bin
  std::vector<int> slots_in_bin_;  // objects each bin receives
  std::vector<int> bin_of_;
  std::vector<Waypoint> plan_;
  std::size_t step_ = 0;
  double step_start_ = 0, condition_since_ = -1;
  bool homing_ = false, done_ = false;
  std::string target_;
};

}  // namespace vbc::app
