#pragma once
/// @file
/// The arm as a policy sees it with noisy joint encoders (`--faults encoder=SIGMA`): the
/// joint positions carry an offset drawn each tick, and the flange pose and Jacobian are
/// those at the offset joints (to first order: the offset's twist, e_J_e * dq, applied to the
/// true flange pose). Commands go to the real arm.

#include "vbc/sim/arm_interface.hpp"

namespace vbc::app {

class NoisyEncoders : public sim::ArmInterface {
 public:
  explicit NoisyEncoders(sim::ArmInterface& arm) : arm_(arm), dq_(static_cast<unsigned>(arm.dof()), 0.0) {}
  /// The offsets [rad] of this tick, one per joint.
  void set_offsets(const vpColVector& dq) { dq_ = dq; }

  std::size_t dof() const override { return arm_.dof(); }
  vpColVector q() const override { return arm_.q() + dq_; }
  vpColVector qdot() const override { return arm_.qdot(); }
  const sim::JointLimits& limits() const override { return arm_.limits(); }
  vpHomogeneousMatrix b_M_e() const override;
  vpMatrix e_J_e() const override { return arm_.e_J_e(); }
  vpHomogeneousMatrix e_M_c() const override { return arm_.e_M_c(); }
  double gripper_opening() const override { return arm_.gripper_opening(); }
  double gripper_max_opening() const override { return arm_.gripper_max_opening(); }
  bool holding() const override { return arm_.holding(); }
  sim::CommandStatus command(const vpColVector& qdot, double gripper) override {
    return arm_.command(qdot, gripper);
  }

 private:
  sim::ArmInterface& arm_;
  vpColVector dq_;
};

}  // namespace vbc::app
