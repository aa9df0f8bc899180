// learned_skill_config: the learned policy's skill is the expert's with faster convergence,
// the same limits and tolerances. The straight move is checked against its closed form on a
// flange whose joints are its own twist (Jacobian the identity).

#include <cmath>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>

#include "vbc/app/loop/learned_policy.hpp"
#include "vbc/control/straight_move.hpp"

namespace vbc::app {
namespace {

TEST(LearnedSkillConfig, KeepsTheExpertsLimitsTolerancesAndGeometry) {
  const control::SkillConfig expert;
  const control::SkillConfig learned = learned_skill_config();
  EXPECT_EQ(learned.servo.max_joint_velocity, expert.servo.max_joint_velocity);
  EXPECT_EQ(learned.servo.max_joint_acceleration, expert.servo.max_joint_acceleration);
  EXPECT_EQ(learned.servo.feature_tolerance, expert.servo.feature_tolerance);
  EXPECT_EQ(learned.position_tolerance, expert.position_tolerance);
  EXPECT_EQ(learned.rotation_tolerance, expert.rotation_tolerance);
  EXPECT_EQ(learned.approach_position_tolerance, expert.approach_position_tolerance);
  EXPECT_EQ(learned.move_speed, expert.move_speed);
  EXPECT_EQ(learned.move_tolerance, expert.move_tolerance);
  EXPECT_EQ(learned.approach_height, expert.approach_height);
  EXPECT_EQ(learned.pre_grasp_height, expert.pre_grasp_height);
  EXPECT_EQ(learned.phase_timeout, expert.phase_timeout);
  EXPECT_GT(learned.servo.gain_at_infinity, expert.servo.gain_at_infinity);
  EXPECT_GT(learned.move_gain, expert.move_gain);
  EXPECT_NO_THROW(control::validate(learned));
  EXPECT_EQ(LearnedPolicyConfig{}.skill.move_gain, learned.move_gain);  // the policy's default
}

// Ticks of a straight move of the flange `distance` down, from rest, until it is within the
// move tolerance; every command within the speed and acceleration limits.
double straight_move_seconds(const control::SkillConfig& config, double distance) {
  control::StraightMoveArm arm;
  arm.b_M_e = vpHomogeneousMatrix(0.4, 0.0, 0.3, M_PI, 0, 0);
  arm.e_J_e.eye(6);
  arm.q = vpColVector(6, 0.0);
  const vpHomogeneousMatrix b_M_goal = vpHomogeneousMatrix(0, 0, -distance, 0, 0, 0) * arm.b_M_e;
  vpColVector qdot(6, 0.0);
  const double dt = config.servo.period;
  for (int tick = 1; tick < 1000; ++tick) {
    const auto step = control::straight_move_step(config, arm, vpHomogeneousMatrix(), b_M_goal, qdot);
    if (!step) return -1;
    for (unsigned j = 0; j < 6; ++j) {
      EXPECT_LE(std::fabs(step->qdot[j]), config.servo.max_joint_velocity + 1e-9);
      EXPECT_LE(std::fabs(step->qdot[j] - qdot[j]), config.servo.max_joint_acceleration * dt + 1e-9);
    }
    qdot = step->qdot;
    arm.b_M_e = arm.b_M_e * vpExponentialMap::direct(qdot, dt);
    if (step->remaining_m < config.move_tolerance) return tick * dt;
  }
  return -1;
}

// At the speed v until the distance left is v / k, then exponentially at the gain k down to
// the tolerance: d / v - 1 / k + ln(v / (k tol)) / k, plus the ramp to v within the
// acceleration limit (v / a / 2 of lost time). Both within two ticks of it; the learned
// skill's move is shorter by the difference of the two closed forms.
TEST(LearnedSkillConfig, StraightMovesEndSoonerAsTheirClosedFormSays) {
  const double distance = 0.10;
  auto closed_form = [&](const control::SkillConfig& c) {
    const double v = c.move_speed, k = c.move_gain, tol = c.move_tolerance;
    return distance / v - 1 / k + std::log(v / (k * tol)) / k + 0.5 * v / c.servo.max_joint_acceleration;
  };
  for (control::SkillConfig c : {control::SkillConfig{}, learned_skill_config()}) {
    c.servo.period = 1.0 / 30;
    const double t = straight_move_seconds(c, distance);
    ASSERT_GT(t, 0) << "move_gain " << c.move_gain;
    EXPECT_NEAR(t, closed_form(c), 2 * c.servo.period) << "move_gain " << c.move_gain;
  }
  control::SkillConfig expert, learned = learned_skill_config();
  expert.servo.period = learned.servo.period = 1.0 / 30;
  EXPECT_LT(straight_move_seconds(learned, distance), 0.7 * straight_move_seconds(expert, distance));
}

}  // namespace
}  // namespace vbc::app
