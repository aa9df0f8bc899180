// VisualServo against ViSP's free-flying camera simulator (vpSimulatorCamera, visp_robot, in
// the tests only): e_J_e = I and e_M_c = I, so the joint velocities are the camera twist.
// Expectations are independent of the code under test: ground-truth poses from the simulator,
// the analytic exponential decay, finite differences of projected corners, the limits as
// configured.

#include "vbc/control/visual_servo.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include "servo_test_util.hpp"

namespace vbc::control {
namespace {

using internal::angle_of;
using internal::facing;
using internal::max_abs;
using internal::measure;
using internal::test_camera;

ServoConfig base_config(ServoScheme scheme) {
  ServoConfig c;
  c.scheme = scheme;
  c.tag_size = internal::kTagSize;
  c.max_joint_velocity = 10.0;       // out of the way unless a test is about limits
  c.max_joint_acceleration = 1e4;
  return c;
}

struct LoopRun {
  bool converged = false;
  int ticks = 0;
  vpHomogeneousMatrix w_M_c;  // final ground-truth camera pose (w = tag frame)
  double path = 0;            // camera path length [m]
  std::vector<ServoResult> results;
};

// Closed loop: vpSimulatorCamera integrates the command; the tag is the world frame.
LoopRun run(VisualServo& servo, const vpHomogeneousMatrix& c_M_t0, int max_ticks,
        bool stop_at_convergence = true) {
  vpSimulatorCamera robot;
  robot.setSamplingTime(servo.config().period);
  robot.setMaxTranslationVelocity(100);
  robot.setMaxRotationVelocity(100);
  robot.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
  robot.setPosition(c_M_t0.inverse());
  LoopRun out;
  for (int k = 0; k < max_ticks; ++k) {
    const vpHomogeneousMatrix w_M_c = robot.getPosition();
    const ServoResult r = servo.tick(measure(w_M_c.inverse(), servo.camera()));
    out.results.push_back(r);
    out.ticks = k + 1;
    if (r.status == ServoStatus::kConverged) {
      out.converged = true;
      if (stop_at_convergence) break;
    }
    if (!is_servoing(r.status)) break;
    robot.setVelocity(vpRobot::CAMERA_FRAME, r.qdot);
    out.path += (robot.getPosition().getTranslationVector() - w_M_c.getTranslationVector())
                    .frobeniusNorm();
  }
  out.w_M_c = robot.getPosition();
  return out;
}

// Ground-truth error to the nearer (in rotation) of the two goals a square tag allows.
void goal_error(const vpHomogeneousMatrix& cd_M_t, const vpHomogeneousMatrix& w_M_c, double& t,
                double& r) {
  t = r = 1e9;
  for (double turn : {0.0, M_PI}) {
    const vpHomogeneousMatrix goal = cd_M_t * vpHomogeneousMatrix(0, 0, 0, 0, 0, turn);
    const vpHomogeneousMatrix cd_M_c = goal * w_M_c;  // w = t
    if (angle_of(cd_M_c) < r) {
      r = angle_of(cd_M_c);
      t = cd_M_c.getTranslationVector().frobeniusNorm();
    }
  }
}

TEST(VisualServo, ConstantGainPbvsErrorDecaysExponentiallyAtTheGain) {
  ServoConfig c = base_config(ServoScheme::kPbvs);
  c.gain_at_zero = c.gain_at_infinity = 0.5;
  c.continuous_start = false;
  c.feature_tolerance = 1e-30;  // run the whole horizon
  VisualServo servo(c, test_camera());
  const vpHomogeneousMatrix cd_M_t = facing(0.3);
  ASSERT_EQ(servo.set_target(cd_M_t), ServoStatus::kRunning);
  const vpHomogeneousMatrix start =
      vpHomogeneousMatrix(0.04, -0.03, 0.05, 0.1, -0.15, 0.3).inverse() * cd_M_t;
  const LoopRun out = run(servo, start, 200, false);
  ASSERT_EQ(out.results.size(), 200u);
  // e(k+1) = (1 - lambda T) e(k): translation and theta-u decay at the same rate.
  const double expected = 1.0 - 0.5 * c.period;
  for (std::size_t k = 1; k < out.results.size(); ++k) {
    const double ratio = std::sqrt(out.results[k].feature_error / out.results[k - 1].feature_error);
    ASSERT_NEAR(ratio, expected, 2e-3) << "tick " << k;
    EXPECT_DOUBLE_EQ(out.results[k].gain, 0.5);
  }
}

TEST(VisualServo, ConstantGainIbvsErrorDecaysExponentiallyAtTheGain) {
  ServoConfig c = base_config(ServoScheme::kIbvs);
  c.gain_at_zero = c.gain_at_infinity = 0.8;
  c.continuous_start = false;
  c.feature_tolerance = 1e-30;
  VisualServo servo(c, test_camera());
  const vpHomogeneousMatrix cd_M_t = facing(0.3);
  ASSERT_EQ(servo.set_target(cd_M_t), ServoStatus::kRunning);
  const vpHomogeneousMatrix start =
      vpHomogeneousMatrix(0.01, -0.008, 0.01, 0.02, -0.03, 0.05).inverse() * cd_M_t;
  const LoopRun out = run(servo, start, 150, false);
  const double expected = 1.0 - 0.8 * c.period;
  for (std::size_t k = 1; k < out.results.size(); ++k) {
    const double ratio = std::sqrt(out.results[k].feature_error / out.results[k - 1].feature_error);
    ASSERT_NEAR(ratio, expected, 5e-3) << "tick " << k;
  }
  // Over the horizon: ln(e) falls at lambda, to 1 %.
  const double slope = std::log(out.results.back().feature_error / out.results.front().feature_error) /
                       (2.0 * c.period * static_cast<double>(out.results.size() - 1));
  EXPECT_NEAR(-slope, -std::log(expected) / c.period, 0.01 * 0.8);
}

TEST(VisualServo, AdaptiveGainFollowsVpAdaptiveGainFormula) {
  ServoConfig c = base_config(ServoScheme::kIbvs);
  c.gain_at_zero = 4.0;
  c.gain_at_infinity = 0.4;
  c.gain_slope_at_zero = 30.0;
  c.continuous_start = false;
  VisualServo servo(c, test_camera());
  const vpHomogeneousMatrix cd_M_t = facing(0.3);
  servo.set_target(cd_M_t);
  const LoopRun out = run(servo, vpHomogeneousMatrix(0.05, 0.02, 0.05, 0.2, 0.1, 0.4).inverse() * cd_M_t, 400);
  ASSERT_TRUE(out.converged);
  const double a = c.gain_at_zero - c.gain_at_infinity, b = c.gain_slope_at_zero / a;
  for (const ServoResult& r : out.results) {
    // qdot = -lambda J+ e, so x = |J+ e|_inf = |qdot|_inf / lambda.
    const double x = max_abs(r.qdot) / r.gain;
    EXPECT_NEAR(r.gain, a * std::exp(-b * x) + c.gain_at_infinity, 1e-9);
  }
  EXPECT_GT(out.results.back().gain, 3.9);  // near the goal the gain tends to lambda(0)
}

class Convergence : public ::testing::TestWithParam<ServoScheme> {};

TEST_P(Convergence, HundredRandomStartsReachOneMillimetreAndHalfADegree) {
  ServoConfig c = base_config(GetParam());
  c.max_joint_velocity = 0.5;
  c.max_joint_acceleration = 5.0;
  const vpHomogeneousMatrix cd_M_t = facing(0.3);
  std::mt19937 rng(20261212);
  int converged = 0;
  for (int i = 0; i < 100; ++i) {
    const vpHomogeneousMatrix start =
        internal::random_start(rng, cd_M_t, 0.08, vpMath::rad(20), vpMath::rad(90), test_camera());
    VisualServo servo(c, test_camera());
    servo.set_target(cd_M_t);
    const LoopRun out = run(servo, start, 1500);
    double te = 0, re = 0;
    goal_error(cd_M_t, out.w_M_c, te, re);
    EXPECT_TRUE(out.converged) << "start " << i << " ticks " << out.ticks;
    EXPECT_LT(te, 1e-3) << "start " << i;
    EXPECT_LT(re, vpMath::rad(0.5)) << "start " << i;
    converged += out.converged;
  }
  EXPECT_EQ(converged, 100);
}

INSTANTIATE_TEST_SUITE_P(Schemes, Convergence,
                         ::testing::Values(ServoScheme::kIbvs, ServoScheme::kPbvs),
                         [](const auto& info) { return std::string(scheme_name(info.param)); });

TEST(VisualServo, IbvsDesiredAndMeanDepthAlsoConverge) {
  for (InteractionDepth d : {InteractionDepth::kDesired, InteractionDepth::kMean}) {
    ServoConfig c = base_config(ServoScheme::kIbvs);
    c.depth = d;
    const vpHomogeneousMatrix cd_M_t = facing(0.3);
    std::mt19937 rng(7);
    for (int i = 0; i < 10; ++i) {
      VisualServo servo(c, test_camera());
      servo.set_target(cd_M_t);
      const LoopRun out = run(servo, internal::random_start(rng, cd_M_t, 0.05, vpMath::rad(15),
                                                        vpMath::rad(30), test_camera()),
                          1500);
      double te = 0, re = 0;
      goal_error(cd_M_t, out.w_M_c, te, re);
      EXPECT_TRUE(out.converged) << depth_name(d) << " start " << i;
      EXPECT_LT(te, 1e-3);
      EXPECT_LT(re, vpMath::rad(0.5));
    }
  }
}

// d s / dt = L v: columns of L against central differences of the projected features when the
// camera moves by a small twist along each axis.
TEST(VisualServo, InteractionMatrixMatchesFiniteDifferences) {
  const vpHomogeneousMatrix cd_M_t = facing(0.3);
  const vpHomogeneousMatrix c_M_t =
      vpHomogeneousMatrix(0.03, -0.02, 0.04, 0.2, -0.1, 0.5).inverse() * cd_M_t;
  for (ServoScheme scheme : {ServoScheme::kIbvs, ServoScheme::kPbvs}) {
    ServoConfig c = base_config(scheme);
    c.choose_closest_desired = false;
    VisualServo servo(c, test_camera());
    servo.set_target(cd_M_t);
    ASSERT_TRUE(is_servoing(servo.tick(measure(c_M_t, test_camera())).status));
    const vpMatrix L = servo.interaction_matrix();
    // Features computed here from first principles.
    auto features = [&](const vpHomogeneousMatrix& M) {
      vpColVector s;
      if (scheme == ServoScheme::kIbvs) {
        s.resize(8);
        auto pts = internal::corners_3d();
        for (std::size_t i = 0; i < 4; ++i) {
          pts[i].track(M);
          s[2 * i] = pts[i].get_x();
          s[2 * i + 1] = pts[i].get_y();
        }
      } else {
        const vpHomogeneousMatrix cd_M_c = cd_M_t * M.inverse();
        vpThetaUVector tu;
        cd_M_c.extract(tu);
        s.resize(6);
        for (unsigned int i = 0; i < 3; ++i) {
          s[i] = cd_M_c[i][3];
          s[3 + i] = tu[i];
        }
      }
      return s;
    };
    ASSERT_EQ(L.getRows(), scheme == ServoScheme::kIbvs ? 8u : 6u);
    ASSERT_EQ(L.getCols(), 6u);
    const double h = 1e-6;
    for (unsigned int j = 0; j < 6; ++j) {
      vpColVector v(6, 0.0);
      v[j] = 1.0;
      const vpColVector sp = features(internal::move_camera(c_M_t, v, h));
      const vpColVector sm = features(internal::move_camera(c_M_t, v, -h));
      for (unsigned int i = 0; i < L.getRows(); ++i) {
        EXPECT_NEAR(L[i][j], (sp[i] - sm[i]) / (2 * h), 1e-6)
            << scheme_name(scheme) << " row " << i << " col " << j;
      }
    }
  }
}

// The pi-about-z choice: the goal in use is the one with the smaller rotation, and from the same
// start the servo with the choice converges whenever the one without does, with no longer a
// camera path. Time to converge: never more than 5 % longer (near a 90 degree turn the two
// goals are equally far and IBVS may take a few ticks more), and much shorter on average.
TEST(VisualServo, PiAboutZChoiceNeverMakesTheResultWorse) {
  const vpHomogeneousMatrix cd_M_t = facing(0.3);
  std::mt19937 rng(99);
  int turned = 0;
  double ticks_with = 0, ticks_without = 0;
  for (int i = 0; i < 40; ++i) {
    const vpHomogeneousMatrix start =
        internal::random_start(rng, cd_M_t, 0.05, vpMath::rad(10), vpMath::rad(180), test_camera());
    const vpHomogeneousMatrix t_M_c = start.inverse();
    const bool expect_turn =
        angle_of(cd_M_t * vpHomogeneousMatrix(0, 0, 0, 0, 0, M_PI) * t_M_c) < angle_of(cd_M_t * t_M_c);
    for (ServoScheme scheme : {ServoScheme::kIbvs, ServoScheme::kPbvs}) {
      ServoConfig with = base_config(scheme);
      ServoConfig without = with;
      without.choose_closest_desired = false;
      VisualServo a(with, test_camera()), b(without, test_camera());
      a.set_target(cd_M_t);
      b.set_target(cd_M_t);
      const LoopRun ra = run(a, start, 2000), rb = run(b, start, 2000);
      EXPECT_EQ(a.desired_turned(), expect_turn) << "start " << i;
      EXPECT_FALSE(b.desired_turned());
      EXPECT_LE(angle_of(a.desired_pose() * t_M_c), angle_of(cd_M_t * t_M_c) + 1e-12);
      if (rb.converged) {
        EXPECT_TRUE(ra.converged) << scheme_name(scheme) << " start " << i;
        EXPECT_LE(ra.ticks, 1.05 * rb.ticks) << scheme_name(scheme) << " start " << i;
        ticks_with += ra.ticks;
        ticks_without += rb.ticks;
        EXPECT_LE(ra.path, rb.path * 1.0001 + 1e-9) << scheme_name(scheme) << " start " << i;
      }
      EXPECT_TRUE(ra.converged) << scheme_name(scheme) << " start " << i;
    }
    turned += expect_turn;
  }
  EXPECT_GT(turned, 5);  // the sample exercises the turned case
  EXPECT_LT(ticks_with, 0.9 * ticks_without);
}

TEST(VisualServo, SaturationHoldsAtEveryTick) {
  for (ServoScheme scheme : {ServoScheme::kIbvs, ServoScheme::kPbvs}) {
    ServoConfig c = base_config(scheme);
    c.gain_at_zero = 4.0;
    c.gain_at_infinity = 2.0;
    c.max_joint_velocity = 0.05;
    c.max_joint_acceleration = 0.2;
    const vpHomogeneousMatrix cd_M_t = facing(0.3);
    std::mt19937 rng(5);
    int saturated = 0, limited = 0;
    for (int i = 0; i < 10; ++i) {
      VisualServo servo(c, test_camera());
      servo.set_target(cd_M_t);
      const LoopRun out = run(servo, internal::random_start(rng, cd_M_t, 0.08, vpMath::rad(20),
                                                        vpMath::rad(60), test_camera()),
                          3000);
      EXPECT_TRUE(out.converged) << scheme_name(scheme) << " start " << i;
      vpColVector prev(6, 0.0);
      for (const ServoResult& r : out.results) {
        ASSERT_LE(max_abs(r.qdot), c.max_joint_velocity * (1 + 1e-12));
        ASSERT_LE(max_abs(r.qdot - prev), c.max_joint_acceleration * c.period * (1 + 1e-9));
        prev = r.qdot;
        saturated += r.velocity_saturated;
        limited += r.acceleration_limited;
      }
    }
    EXPECT_GT(saturated, 0);  // the limits were exercised
    EXPECT_GT(limited, 0);
  }
}

// Losing any non-empty subset of the four corners (or the pose) stops safely: the status
// says so, and the command brakes along its direction at the acceleration limit to zero.
TEST(VisualServo, LosingOneToFourCornersGivesASafeStop) {
  ServoConfig c = base_config(ServoScheme::kIbvs);
  c.max_joint_velocity = 0.2;
  c.max_joint_acceleration = 1.0;
  const vpHomogeneousMatrix cd_M_t = facing(0.3);
  const vpHomogeneousMatrix start =
      vpHomogeneousMatrix(0.06, 0.04, 0.05, 0.2, 0.1, 0.6).inverse() * cd_M_t;
  for (int mask = 1; mask < 16; ++mask) {
    VisualServo servo(c, test_camera());
    servo.set_target(cd_M_t);
    LoopRun out = run(servo, start, 20, false);  // moving at speed
    ASSERT_EQ(out.results.back().status, ServoStatus::kRunning);
    vpColVector prev = out.results.back().qdot;
    const double speed0 = max_abs(prev);
    ASSERT_GT(speed0, 0.1);
    ServoInput in = measure(out.w_M_c.inverse(), test_camera());
    for (int i = 0; i < 4; ++i) in.corner_visible[i] = !(mask & (1 << i));
    const int ticks_to_stop =
        static_cast<int>(std::ceil(speed0 / (c.max_joint_acceleration * c.period)));
    for (int k = 0; k < ticks_to_stop + 3; ++k) {
      const ServoResult r = servo.tick(in);
      ASSERT_EQ(r.status, ServoStatus::kFeaturesLost) << "mask " << mask;
      ASSERT_EQ(r.qdot.size(), 6u);
      EXPECT_LE(max_abs(r.qdot), max_abs(prev) + 1e-15);
      EXPECT_LE(max_abs(r.qdot - prev), c.max_joint_acceleration * c.period * (1 + 1e-9));
      // same direction: qdot = s * prev with 0 <= s <= 1
      const double s = prev.frobeniusNorm() > 0 ? vpColVector::dotProd(r.qdot, prev) / prev.sumSquare() : 0;
      EXPECT_NEAR((r.qdot - prev * s).frobeniusNorm(), 0, 1e-12);
      if (k >= ticks_to_stop - 1) {
        EXPECT_EQ(max_abs(r.qdot), 0.0) << "mask " << mask << " k " << k;
      }
      prev = r.qdot;
    }
  }
}

TEST(VisualServo, PbvsLosingThePoseGivesASafeStop) {
  ServoConfig c = base_config(ServoScheme::kPbvs);
  c.max_joint_acceleration = 1.0;
  VisualServo servo(c, test_camera());
  servo.set_target(facing(0.3));
  const LoopRun out = run(servo, vpHomogeneousMatrix(0.05, 0, 0.05, 0, 0.2, 0).inverse() * facing(0.3), 10, false);
  ServoInput in = measure(out.w_M_c.inverse(), test_camera());
  in.pose_visible = false;
  double prev = max_abs(out.results.back().qdot);
  for (int k = 0; k < 100; ++k) {
    const ServoResult r = servo.tick(in);
    ASSERT_EQ(r.status, ServoStatus::kFeaturesLost);
    ASSERT_LE(max_abs(r.qdot), prev);
    prev = max_abs(r.qdot);
  }
  EXPECT_EQ(prev, 0.0);
}

// A task switch (new target) or a resumption after a stop starts from the current command:
// no velocity jump, with the acceleration limit out of the way to show it is the law's doing.
TEST(VisualServo, ContinuousStartHasNoVelocityJumpOnATaskSwitch) {
  ServoConfig c = base_config(ServoScheme::kIbvs);
  VisualServo servo(c, test_camera());
  servo.set_target(facing(0.3));
  const vpHomogeneousMatrix start = vpHomogeneousMatrix(0.06, 0.04, 0.05, 0.2, 0.1, 0.6).inverse() * facing(0.3);
  const LoopRun out = run(servo, start, 15, false);
  const vpColVector before = out.results.back().qdot;
  ASSERT_GT(max_abs(before), 0.05);
  ASSERT_EQ(servo.set_target(facing(0.25) * vpHomogeneousMatrix(0.02, 0, 0, 0, 0, 0.3)),
            ServoStatus::kRunning);
  const ServoResult first = servo.tick(measure(out.w_M_c.inverse(), test_camera()));
  EXPECT_NEAR((first.qdot - before).frobeniusNorm(), 0.0, 1e-12);
  EXPECT_FALSE(first.acceleration_limited);
  // and the new task then converges
  const LoopRun after = run(servo, out.w_M_c.inverse(), 1500);
  EXPECT_TRUE(after.converged);
}

TEST(VisualServo, HeldUntilReleasedThenStartsFromRest) {
  ServoConfig c = base_config(ServoScheme::kIbvs);
  VisualServo servo(c, test_camera());
  servo.set_target(facing(0.3));
  const vpHomogeneousMatrix c_M_t = vpHomogeneousMatrix(0.06, 0.04, 0.05, 0.2, 0.1, 0.6).inverse() * facing(0.3);
  ServoInput in = measure(c_M_t, test_camera());
  in.released = false;
  for (int k = 0; k < 5; ++k) {
    const ServoResult r = servo.tick(in);
    EXPECT_EQ(r.status, ServoStatus::kRunning);
    EXPECT_EQ(max_abs(r.qdot), 0.0);
    EXPECT_EQ(servo.time(), 0.0);
  }
  in.released = true;
  // Without the continuous start the first released command would be -lambda J+ e at once.
  ServoConfig jump = c;
  jump.continuous_start = false;
  VisualServo reference(jump, test_camera());
  reference.set_target(facing(0.3));
  const double full = max_abs(reference.tick(in).qdot);
  const ServoResult r0 = servo.tick(in);
  EXPECT_EQ(max_abs(r0.qdot), 0.0);  // t = 0 on the first released tick
  const ServoResult r1 = servo.tick(measure(c_M_t, test_camera()));
  EXPECT_LT(max_abs(r1.qdot), 0.25 * full);
  EXPECT_GT(max_abs(r1.qdot), 0.0);
}

// Detector noise (0.3 px on each corner) and a depth 5 % off: IBVS keeps servoing (no tick
// stops) and, averaged over the last 100 ticks (4 s), stays within 5 mm and 1 degree of the
// goal (measured over these 10 starts: 2.0 to 3.7 mm, 0.37 to 0.69 deg for a 5 cm tag at 0.3 m
// with the default gain; single ticks jitter more). The feature threshold sits below this noise floor, so the servo does not
// declare convergence: callers decide on pose tolerances, as PickPlaceSkill does.
TEST(VisualServo, IbvsToleratesCornerNoiseAndDepthError) {
  ServoConfig c = base_config(ServoScheme::kIbvs);
  c.max_joint_velocity = 0.5;
  c.max_joint_acceleration = 5.0;
  const vpHomogeneousMatrix cd_M_t = facing(0.3);
  std::mt19937 rng(31);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int i = 0; i < 10; ++i) {
    VisualServo servo(c, test_camera());
    servo.set_target(cd_M_t);
    vpHomogeneousMatrix c_M_t = internal::random_start(rng, cd_M_t, 0.06, vpMath::rad(15),
                                                       vpMath::rad(45), test_camera());
    double te_sum = 0, re_sum = 0;
    for (int k = 0; k < 500; ++k) {
      ServoInput in = measure(c_M_t, test_camera());
      for (auto& p : in.corners_px) p.set_uv(p.get_u() + noise(rng), p.get_v() + noise(rng));
      in.c_M_t[0][3] *= 1.05;  // pose-based depth 5 % long
      in.c_M_t[1][3] *= 1.05;
      in.c_M_t[2][3] *= 1.05;
      const ServoResult r = servo.tick(in);
      ASSERT_TRUE(is_servoing(r.status)) << status_name(r.status);
      EXPECT_NE(r.status, ServoStatus::kConverged);
      c_M_t = internal::move_camera(c_M_t, r.qdot, c.period);
      if (k >= 400) {
        double te = 0, re = 0;
        goal_error(cd_M_t, c_M_t.inverse(), te, re);
        te_sum += te;
        re_sum += re;
      }
    }
    EXPECT_LT(te_sum / 100, 5e-3) << "start " << i;
    EXPECT_LT(re_sum / 100, vpMath::rad(1.0)) << "start " << i;
  }
}

TEST(VisualServo, TickBeforeAnyTargetStops) {
  VisualServo servo(base_config(ServoScheme::kIbvs), test_camera());
  const ServoResult r = servo.tick(measure(facing(0.3), test_camera()));
  EXPECT_EQ(r.status, ServoStatus::kNoTarget);
  EXPECT_EQ(r.qdot.size(), 6u);
  EXPECT_EQ(max_abs(r.qdot), 0.0);
}

TEST(VisualServo, RejectsBadSetup) {
  ServoConfig bad = base_config(ServoScheme::kIbvs);
  bad.period = 0;
  EXPECT_THROW(VisualServo(bad, test_camera()), std::invalid_argument);
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(-600, 600, 320, 240);
  EXPECT_THROW(VisualServo(base_config(ServoScheme::kIbvs), cam), std::invalid_argument);
  vpHomogeneousMatrix e_M_c;
  e_M_c[0][0] = 2;  // not a rotation
  EXPECT_THROW(VisualServo(base_config(ServoScheme::kIbvs), test_camera(), e_M_c),
               std::invalid_argument);
}

}  // namespace
}  // namespace vbc::control
