#include "vbc/control/command_limits.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace vbc::control {
namespace {

vpColVector vec(std::initializer_list<double> v) {
  vpColVector out(static_cast<unsigned int>(v.size()));
  unsigned int i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

TEST(CommandLimits, VelocitySaturationScalesUniformly) {
  vpColVector q = vec({0.5, -2.0, 1.0});
  EXPECT_TRUE(saturate_velocity(q, 1.0));
  EXPECT_DOUBLE_EQ(q[0], 0.25);
  EXPECT_DOUBLE_EQ(q[1], -1.0);
  EXPECT_DOUBLE_EQ(q[2], 0.5);
  vpColVector small = vec({0.1, -0.2});
  EXPECT_FALSE(saturate_velocity(small, 1.0));
  EXPECT_DOUBLE_EQ(small[1], -0.2);
}

TEST(CommandLimits, AccelerationLimitScalesTheChange) {
  vpColVector q = vec({1.0, 0.0});
  const vpColVector prev = vec({0.0, 0.5});
  EXPECT_TRUE(limit_acceleration(q, prev, 2.0, 0.1));  // step 0.2
  // change (1, -0.5) scaled by 0.2
  EXPECT_NEAR(q[0], 0.2, 1e-15);
  EXPECT_NEAR(q[1], 0.4, 1e-15);
  vpColVector from_rest = vec({1.0, 1.0});
  EXPECT_TRUE(limit_acceleration(from_rest, vpColVector(), 1.0, 0.1));  // wrong size = rest
  EXPECT_NEAR(from_rest[0], 0.1, 1e-15);
}

TEST(CommandLimits, JointClampKeepsEveryJointInsideAndCanAlwaysBrake) {
  JointClamp c;
  c.margin = 0.01;
  c.max_velocity = 1.0;
  c.max_acceleration = 2.0;
  c.period = 0.01;
  const vpColVector q_min = vec({-1, -1}), q_max = vec({1, 0.5});
  vpColVector q = vec({0.0, 0.0});
  vpColVector prev(2, 0.0);
  // Push both joints hard toward their upper limits; integrate.
  for (int k = 0; k < 1000; ++k) {
    vpColVector qdot = vec({1.0, 1.0});
    limit_acceleration(qdot, prev, c.max_acceleration, c.period);
    clamp_to_joint_limits(qdot, q, q_min, q_max, c);
    // speed toward a bound never exceeds what braking at a_max allows
    for (unsigned int i = 0; i < 2; ++i) {
      const double d = q_max[i] - c.margin - q[i];
      ASSERT_LE(qdot[i], std::sqrt(2 * c.max_acceleration * std::max(d, 0.0)) + 1e-12);
    }
    q += qdot * c.period;
    prev = qdot;
    ASSERT_LE(q[0], q_max[0] - c.margin + 1e-12);
    ASSERT_LE(q[1], q_max[1] - c.margin + 1e-12);
  }
  EXPECT_NEAR(q[1], q_max[1] - c.margin, 1e-3);  // it got there
}

TEST(CommandLimits, JointOutsideIsDrivenBack) {
  JointClamp c;
  vpColVector qdot = vec({0.5});
  EXPECT_TRUE(clamp_to_joint_limits(qdot, vec({1.2}), vec({-1}), vec({1}), c));
  EXPECT_LT(qdot[0], 0.0);
  EXPECT_GE(qdot[0], -c.max_velocity);
}

TEST(CommandLimits, BrakingReachesZeroAtTheAccelerationLimit) {
  vpColVector v = vec({0.3, -0.15});
  int ticks = 0;
  while (v.frobeniusNorm() > 0) {
    const vpColVector next = braking_command(v, 1.0, 0.1);
    EXPECT_NEAR(std::fabs(v[0]) - std::fabs(next[0]), std::min(0.1, std::fabs(v[0])), 1e-12);
    if (next[0] != 0) {
      EXPECT_NEAR(next[1] / next[0], -0.5, 1e-12);  // direction kept
    }
    v = next;
    ASSERT_LT(++ticks, 10);
  }
  EXPECT_EQ(ticks, 3);
}

}  // namespace
}  // namespace vbc::control
