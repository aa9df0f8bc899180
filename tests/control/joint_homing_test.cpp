#include "vbc/control/joint_homing.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace vbc::control {
namespace {

vpColVector vec(const std::vector<double>& v) { return vpColVector(v); }

double max_abs(const vpColVector& v) {
  double m = 0;
  for (unsigned i = 0; i < v.size(); ++i) m = std::max(m, std::fabs(v[i]));
  return m;
}

// An ideal velocity-controlled arm (q += qdot dt) returning from a folded posture while still
// moving: it must arrive within the time a trapezoid at the limits plus the P tail allows,
// never exceeding the velocity and acceleration limits on the way.
TEST(JointHoming, ReturnsWithinTheLimitsAndInBoundedTime) {
  const JointHomingConfig cfg;
  const double vmax = 1.0, amax = 4.0;
  JointHoming homing(cfg, vmax, amax);
  const vpColVector home = vec({0, 0, 1.3, 0.27, -1.5708, 0});
  vpColVector q = vec({0.9, 0.4, 2.1, -0.6, -3.0, 2.5});
  vpColVector qdot = vec({0.5, -0.5, 0, 0.3, 0, -0.8});
  homing.set_home(home);
  homing.start(qdot);
  ASSERT_TRUE(homing.active());
  const double dt = 1.0 / 30;
  const double distance = max_abs(home - q);  // 2.5 rad
  const double bound = distance / vmax + 2 * vmax / amax +
                       std::log(cfg.gain * distance / cfg.tolerance) / cfg.gain;
  double t = 0;
  while (auto cmd = homing.tick(q, dt)) {
    EXPECT_LE(max_abs(*cmd), vmax + 1e-12);
    EXPECT_LE(max_abs(*cmd - qdot), amax * dt + 1e-12) << "at t = " << t;
    qdot = *cmd;
    q += qdot * dt;
    t += dt;
    ASSERT_LT(t, bound) << "not home after the analytic bound";
  }
  EXPECT_FALSE(homing.active());
  EXPECT_LT(max_abs(home - q), cfg.tolerance);
}

TEST(JointHoming, AlreadyHomeEndsAtOnce) {
  JointHoming homing({}, 1.0, 4.0);
  homing.set_home(vec({0.1, 0.2}));
  homing.start(vec({0, 0}));
  EXPECT_FALSE(homing.tick(vec({0.12, 0.19}), 0.03).has_value());
  EXPECT_FALSE(homing.active());
}

TEST(JointHoming, NothingStartsWithoutAHomeOrWithAnotherArm) {
  JointHoming homing({}, 1.0, 4.0);
  homing.start(vec({0, 0}));
  EXPECT_FALSE(homing.active());
  EXPECT_FALSE(homing.tick(vec({1, 1}), 0.03).has_value());
  homing.set_home(vec({0, 0, 0}));
  homing.start(vec({0, 0, 0}));
  EXPECT_FALSE(homing.tick(vec({1, 1}), 0.03).has_value());  // 2 joints against a home of 3
  EXPECT_FALSE(homing.active());
}

TEST(JointHoming, InvalidConfigNamesTheField) {
  JointHomingConfig cfg;
  cfg.tolerance = 0;
  try {
    JointHoming homing(cfg, 1.0, 4.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("JointHomingConfig::tolerance = 0"), std::string::npos);
  }
  EXPECT_THROW(JointHoming({}, 0.0, 4.0), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::control
