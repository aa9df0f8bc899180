// VisualServo's joint mapping against synthetic arm Jacobians: exactness where e_J_e is well
// conditioned (checked against ViSP's own camera-frame law, a second implementation), bounded
// commands through a singularity, joint limits, eye-to-hand, and malformed inputs.

#include "vbc/control/visual_servo.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/visual_features/vpFeatureBuilder.h>

#include "servo_test_util.hpp"

namespace vbc::control {
namespace {

using internal::all_finite;
using internal::angle_of;
using internal::facing;
using internal::max_abs;
using internal::measure;
using internal::test_camera;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ServoConfig plain_config(ServoScheme scheme) {
  ServoConfig c;
  c.scheme = scheme;
  c.tag_size = internal::kTagSize;
  c.gain_at_zero = c.gain_at_infinity = 0.7;
  c.continuous_start = false;
  c.max_joint_velocity = 1e6;
  c.max_joint_acceleration = 1e9;
  return c;
}

// U diag(sv) V^T with random orthonormal U, V (seeded).
vpMatrix with_singular_values(std::mt19937& rng, const std::vector<double>& sv, unsigned int cols,
                              vpMatrix* U_out = nullptr, vpMatrix* V_out = nullptr) {
  std::normal_distribution<double> n(0, 1);
  auto orthonormal = [&](unsigned int k) {
    vpMatrix A(k, k);
    for (unsigned int i = 0; i < k; ++i)
      for (unsigned int j = 0; j < k; ++j) A[i][j] = n(rng);
    vpColVector w;
    vpMatrix V;
    A.svd(w, V);  // A becomes U
    return A;
  };
  const vpMatrix U = orthonormal(6), V = orthonormal(cols);
  vpMatrix S(6, cols, 0.0);
  for (unsigned int i = 0; i < sv.size(); ++i) S[i][i] = sv[i];
  if (U_out) *U_out = U;
  if (V_out) *V_out = V;
  return U * S * V.t();
}

// ViSP's camera-frame law on the same measurement, built here independently: the reference
// camera twist v_c = -lambda L+ e.
vpColVector reference_twist(ServoScheme scheme, const vpHomogeneousMatrix& cd_M_t,
                            const vpHomogeneousMatrix& c_M_t, double lambda) {
  const vpCameraParameters cam = test_camera();
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(lambda);
  std::array<vpFeaturePoint, 4> s, sd;
  vpFeatureTranslation t(vpFeatureTranslation::cdMc), td(vpFeatureTranslation::cdMc);
  vpFeatureThetaU tu(vpFeatureThetaU::cdRc), tud(vpFeatureThetaU::cdRc);
  if (scheme == ServoScheme::kIbvs) {
    const ServoInput in = measure(c_M_t, cam);
    auto pts = internal::corners_3d();
    for (std::size_t i = 0; i < 4; ++i) {
      vpFeatureBuilder::create(s[i], cam, in.corners_px[i]);
      vpPoint p = pts[i];
      p.track(c_M_t);
      s[i].set_Z(p.get_Z());
      vpPoint q = pts[i];
      q.track(cd_M_t);
      sd[i].buildFrom(q.get_x(), q.get_y(), q.get_Z());
      task.addFeature(s[i], sd[i]);
    }
  } else {
    const vpHomogeneousMatrix cd_M_c = cd_M_t * c_M_t.inverse();
    t.buildFrom(cd_M_c);
    tu.buildFrom(cd_M_c);
    task.addFeature(t, td);
    task.addFeature(tu, tud);
  }
  return task.computeControlLaw();
}

const vpHomogeneousMatrix kStart =
    vpHomogeneousMatrix(0.04, -0.03, 0.05, 0.15, -0.1, 0.4).inverse() * facing(0.3);

TEST(VisualServoArm, JointMappingIsExactWhereTheJacobianIsWellConditioned) {
  std::mt19937 rng(3);
  const vpHomogeneousMatrix e_M_c(0.02, -0.03, 0.08, 0.1, 0.2, -0.3);
  const vpVelocityTwistMatrix c_V_e(e_M_c.inverse());
  for (ServoScheme scheme : {ServoScheme::kIbvs, ServoScheme::kPbvs}) {
    for (unsigned int n : {6u, 7u}) {
      ServoConfig c = plain_config(scheme);
      c.choose_closest_desired = false;
      VisualServo servo(c, test_camera(), e_M_c);
      servo.set_target(facing(0.3));
      ServoInput in = measure(kStart, test_camera());
      in.e_J_e = with_singular_values(rng, {1.5, 1.2, 1.0, 0.9, 0.7, 0.5}, n);
      const ServoResult r = servo.tick(in);
      ASSERT_EQ(r.status, ServoStatus::kRunning);
      ASSERT_FALSE(r.damped);
      ASSERT_EQ(r.qdot.size(), n);
      const vpColVector v_ref = reference_twist(scheme, facing(0.3), kStart, 0.7);
      const vpMatrix A = vpMatrix(c_V_e) * in.e_J_e;  // camera twist per joint velocity
      // the joints produce exactly ViSP's camera twist, with the least joint motion
      EXPECT_LT((A * r.qdot - v_ref).frobeniusNorm(), 1e-10 * v_ref.frobeniusNorm());
      EXPECT_LT((r.qdot - A.pseudoInverse() * v_ref).frobeniusNorm(), 1e-10 * r.qdot.frobeniusNorm());
      EXPECT_LT((r.v_c - v_ref).frobeniusNorm(), 1e-10 * v_ref.frobeniusNorm());
    }
  }
}

TEST(VisualServoArm, CommandStaysBoundedAndContinuousThroughASingularity) {
  std::mt19937 rng(4);
  ServoConfig c = plain_config(ServoScheme::kIbvs);
  c.singular_threshold = 0.05;
  c.max_damping = 0.05;
  vpMatrix U, V;
  with_singular_values(rng, {1, 1, 1, 1, 1, 1}, 6, &U, &V);
  const ServoInput base = measure(kStart, test_camera());
  const vpColVector v_ref = reference_twist(ServoScheme::kIbvs, facing(0.3), kStart, 0.7);
  vpColVector prev;
  double worst_plain = 0;
  int damped = 0;
  for (int k = -200; k <= 200; ++k) {
    const double s = 0.2 * std::fabs(k) / 200.0;  // the smallest singular value of e_J_e
    vpMatrix S(6, 6, 0.0);
    const double sv[6] = {1.2, 1.0, 0.9, 0.8, 0.7, s};
    for (int i = 0; i < 6; ++i) S[i][i] = sv[i];
    VisualServo servo(c, test_camera());
    servo.set_target(facing(0.3));
    ServoInput in = base;
    in.e_J_e = U * S * V.t();
    const ServoResult r = servo.tick(in);
    ASSERT_EQ(r.status, ServoStatus::kRunning) << s;
    ASSERT_TRUE(all_finite(r.qdot));
    EXPECT_EQ(r.damped, s < c.singular_threshold) << s;  // sigma_min(A) = s here (c_V_e = I)
    EXPECT_NEAR(r.min_singular_value, s, 1e-9);
    if (!r.damped) {  // exact away from the singularity
      EXPECT_LT((in.e_J_e * r.qdot - v_ref).frobeniusNorm(), 1e-9 * v_ref.frobeniusNorm()) << s;
    }
    damped += r.damped;
    // qdot = A_dls+ v_ref with v_ref ViSP's camera twist and |A_dls+| bounded by
    // max(1 / threshold, 1 / (2 max_damping)) for the weak direction (1 / 0.7 for the others).
    const double bound = v_ref.frobeniusNorm() *
                         std::max(1 / c.singular_threshold, 1 / (2 * c.max_damping));
    EXPECT_LE(r.qdot.frobeniusNorm(), bound * (1 + 1e-9)) << s;
    if (prev.size() > 0) {
      EXPECT_LT((r.qdot - prev).frobeniusNorm(), 0.1) << s;
    }
    prev = r.qdot;
    // ViSP's undamped law on the same task, for contrast
    vpServo plain;
    plain.setServo(vpServo::EYEINHAND_L_cVe_eJe);
    plain.setLambda(0.7);
    plain.set_cVe(vpVelocityTwistMatrix());
    plain.set_eJe(in.e_J_e);
    std::array<vpFeaturePoint, 4> f, fd;
    auto pts = internal::corners_3d();
    for (std::size_t i = 0; i < 4; ++i) {
      vpPoint p = pts[i], q = pts[i];
      p.track(kStart);
      q.track(facing(0.3));
      f[i].buildFrom(p.get_x(), p.get_y(), p.get_Z());
      fd[i].buildFrom(q.get_x(), q.get_y(), q.get_Z());
      plain.addFeature(f[i], fd[i]);
    }
    if (s > 1e-4) worst_plain = std::max(worst_plain, plain.computeControlLaw().frobeniusNorm());
  }
  EXPECT_GT(damped, 10);
  EXPECT_GT(worst_plain, 50 * prev.frobeniusNorm());  // what the damping prevented
}

// A "linear" arm: joint velocities move the camera by v_c = e_J_e qdot with a constant
// Jacobian (e_M_c = I). The goal needs joint k beyond its limit: it must stop at the limit.
TEST(VisualServoArm, RespectsJointLimits) {
  std::mt19937 rng(6);
  for (ServoScheme scheme : {ServoScheme::kIbvs, ServoScheme::kPbvs}) {
    ServoConfig c;
    c.scheme = scheme;
    c.tag_size = internal::kTagSize;
    c.max_joint_velocity = 0.5;
    c.max_joint_acceleration = 4.0;
    const vpMatrix J = with_singular_values(rng, {1.2, 1.1, 1.0, 0.9, 0.8, 0.7}, 6);
    VisualServo servo(c, test_camera());
    servo.set_target(facing(0.3));
    // Joint motion the unconstrained servo needs from kStart: run it once without limits.
    VisualServo free(c, test_camera());
    free.set_target(facing(0.3));
    vpHomogeneousMatrix c_M_t = kStart;
    vpColVector q(6, 0.0);
    for (int k = 0; k < 1500; ++k) {
      ServoInput in = measure(c_M_t, test_camera());
      in.e_J_e = J;
      const ServoResult r = free.tick(in);
      q += r.qdot * c.period;
      c_M_t = internal::move_camera(c_M_t, J * r.qdot, c.period);
    }
    unsigned int k_max = 0;
    for (unsigned int i = 0; i < 6; ++i) k_max = std::fabs(q[i]) > std::fabs(q[k_max]) ? i : k_max;
    ASSERT_GT(std::fabs(q[k_max]), 0.05);
    vpColVector q_min(6, -3.0), q_max(6, 3.0);
    if (q[k_max] > 0) q_max[k_max] = 0.4 * q[k_max]; else q_min[k_max] = 0.4 * q[k_max];

    c_M_t = kStart;
    q = 0;
    int limited = 0;
    for (int k = 0; k < 1500; ++k) {
      ServoInput in = measure(c_M_t, test_camera());
      in.e_J_e = J;
      in.q = q;
      in.q_min = q_min;
      in.q_max = q_max;
      const ServoResult r = servo.tick(in);
      if (!is_servoing(r.status)) break;  // e.g. the tag left the image: a stop is fine
      limited += r.joint_limited;
      q += r.qdot * c.period;
      c_M_t = internal::move_camera(c_M_t, J * r.qdot, c.period);
      for (unsigned int i = 0; i < 6; ++i) {
        ASSERT_GE(q[i], q_min[i]) << scheme_name(scheme) << " joint " << i << " tick " << k;
        ASSERT_LE(q[i], q_max[i]) << scheme_name(scheme) << " joint " << i << " tick " << k;
      }
    }
    EXPECT_GT(limited, 0);
    // it got close to the limit that blocks it (within the margin and a bit)
    const double bound = q[k_max] > 0 ? q_max[k_max] : q_min[k_max];
    EXPECT_NEAR(q[k_max], bound, 0.05) << scheme_name(scheme);
  }
}

// Fixed camera watching a tag on a free-flying flange (e_J_e = I): EYETOHAND_L_cVe_eJe with
// c_M_e each tick. Converges to the desired tag pose in the camera frame.
TEST(VisualServoArm, EyeToHandConverges) {
  const vpHomogeneousMatrix e_M_t(0.0, 0.02, 0.06, 0.0, 0.3, 0.0);
  const vpHomogeneousMatrix cd_M_t = facing(0.35);
  for (ServoScheme scheme : {ServoScheme::kIbvs, ServoScheme::kPbvs}) {
    std::mt19937 rng(11);
    for (int i = 0; i < 20; ++i) {
      ServoConfig c;
      c.scheme = scheme;
      c.mounting = CameraMounting::kEyeToHand;
      c.tag_size = internal::kTagSize;
      VisualServo servo(c, test_camera());
      servo.set_target(cd_M_t);
      const vpHomogeneousMatrix c_M_t0 = internal::random_start(
          rng, cd_M_t, 0.06, vpMath::rad(15), vpMath::rad(60), test_camera());
      vpHomogeneousMatrix c_M_e = c_M_t0 * e_M_t.inverse();
      bool converged = false;
      for (int k = 0; k < 2000 && !converged; ++k) {
        ServoInput in = measure(c_M_e * e_M_t, test_camera());
        in.c_M_e = c_M_e;
        const ServoResult r = servo.tick(in);
        ASSERT_TRUE(is_servoing(r.status)) << status_name(r.status);
        converged = r.status == ServoStatus::kConverged;
        c_M_e = c_M_e * vpExponentialMap::direct(r.qdot, c.period);  // flange twist in e
      }
      EXPECT_TRUE(converged) << scheme_name(scheme) << " start " << i;
      const vpHomogeneousMatrix c_M_t = c_M_e * e_M_t;
      double best = 1e9, te = 0;
      for (double turn : {0.0, M_PI}) {
        const vpHomogeneousMatrix goal = cd_M_t * vpHomogeneousMatrix(0, 0, 0, 0, 0, turn);
        if (angle_of(c_M_t.inverse() * goal) < best) {
          best = angle_of(c_M_t.inverse() * goal);
          te = (c_M_t.getTranslationVector() - goal.getTranslationVector()).frobeniusNorm();
        }
      }
      EXPECT_LT(te, 1e-3) << scheme_name(scheme) << " start " << i;
      EXPECT_LT(best, vpMath::rad(0.5)) << scheme_name(scheme) << " start " << i;
    }
  }
}

// Every malformed input gives its status and the safe stop: finite, no faster than before.
TEST(VisualServoArm, MalformedInputsGiveAStatusNeverAWildCommand) {
  ServoConfig c;
  c.tag_size = internal::kTagSize;
  struct Case {
    const char* name;
    std::function<void(ServoInput&)> spoil;
    ServoStatus expected;
  };
  const std::vector<Case> cases = {
      {"nan corner", [](ServoInput& in) { in.corners_px[2].set_u(kNaN); }, ServoStatus::kInvalidMeasurement},
      {"inf corner", [](ServoInput& in) { in.corners_px[0].set_v(HUGE_VAL); }, ServoStatus::kInvalidMeasurement},
      {"inf pose", [](ServoInput& in) { in.c_M_t[0][3] = HUGE_VAL; }, ServoStatus::kInvalidMeasurement},
      {"nan pose", [](ServoInput& in) { in.c_M_t[1][1] = kNaN; }, ServoStatus::kInvalidMeasurement},
      {"not a rotation", [](ServoInput& in) { in.c_M_t[0][0] *= 3; }, ServoStatus::kInvalidMeasurement},
      {"tag behind camera", [](ServoInput& in) { in.c_M_t = vpHomogeneousMatrix(0, 0, -0.3, 0, 0, 0); }, ServoStatus::kInvalidMeasurement},
      {"tag on the image plane", [](ServoInput& in) { in.c_M_t = vpHomogeneousMatrix(0, 0, 0.0, M_PI, 0, 0); }, ServoStatus::kInvalidMeasurement},
      {"jacobian 5x6", [](ServoInput& in) { in.e_J_e.resize(5, 6); }, ServoStatus::kInvalidJacobian},
      {"jacobian 7x6", [](ServoInput& in) { in.e_J_e.resize(7, 6); }, ServoStatus::kInvalidJacobian},
      {"jacobian 6x0", [](ServoInput& in) { in.e_J_e.resize(6, 0); }, ServoStatus::kInvalidJacobian},
      {"jacobian empty", [](ServoInput& in) { in.e_J_e = vpMatrix(); }, ServoStatus::kInvalidJacobian},
      {"jacobian nan", [](ServoInput& in) { in.e_J_e[3][2] = kNaN; }, ServoStatus::kInvalidJacobian},
      {"q wrong size", [](ServoInput& in) { in.q.resize(5); in.q_min.resize(6); in.q_max.resize(6); in.q_max = 1; in.q_min = -1; }, ServoStatus::kInvalidJacobian},
      {"limits inverted", [](ServoInput& in) { in.q.resize(6); in.q_min.resize(6); in.q_max.resize(6); in.q_min = 1; in.q_max = -1; }, ServoStatus::kInvalidJacobian},
      {"q nan", [](ServoInput& in) { in.q.resize(6); in.q_min.resize(6); in.q_max.resize(6); in.q_min = -1; in.q_max = 1; in.q[0] = kNaN; }, ServoStatus::kInvalidJacobian},
      {"qdot wrong size", [](ServoInput& in) { in.qdot.resize(3); }, ServoStatus::kInvalidJacobian},
      {"tag lost", [](ServoInput& in) { in.pose_visible = false; }, ServoStatus::kFeaturesLost},
  };
  for (const Case& k : cases) {
    VisualServo servo(c, test_camera());
    servo.set_target(facing(0.3));
    vpHomogeneousMatrix c_M_t = kStart;
    ServoResult r;
    for (int i = 0; i < 10; ++i) {  // get moving
      r = servo.tick(measure(c_M_t, test_camera()));
      c_M_t = internal::move_camera(c_M_t, r.qdot, c.period);
    }
    const double before = max_abs(r.qdot);
    ASSERT_GT(before, 0.01);
    ServoInput in = measure(c_M_t, test_camera());
    k.spoil(in);
    const ServoResult bad = servo.tick(in);
    EXPECT_EQ(bad.status, k.expected) << k.name << ": " << status_name(bad.status);
    EXPECT_TRUE(all_finite(bad.qdot)) << k.name;
    EXPECT_EQ(bad.qdot.size(), 6u) << k.name;
    EXPECT_LE(max_abs(bad.qdot), before) << k.name;
    EXPECT_LE(max_abs(bad.qdot - r.qdot), c.max_joint_acceleration * c.period * (1 + 1e-9)) << k.name;
  }
}

TEST(VisualServoArm, DesiredPoseBehindTheCameraIsRejected) {
  ServoConfig c;
  c.tag_size = internal::kTagSize;
  VisualServo servo(c, test_camera());
  EXPECT_EQ(servo.set_target(vpHomogeneousMatrix(0, 0, -0.3, M_PI, 0, 0)), ServoStatus::kInvalidTarget);
  ServoResult r = servo.tick(measure(kStart, test_camera()));
  EXPECT_EQ(r.status, ServoStatus::kInvalidTarget);
  EXPECT_EQ(max_abs(r.qdot), 0.0);
  vpHomogeneousMatrix nan_target = facing(0.3);
  nan_target[2][3] = kNaN;
  EXPECT_EQ(servo.set_target(nan_target), ServoStatus::kInvalidTarget);
  // a corner behind the camera though the centre is in front: 45 degree tilt at 1 cm
  EXPECT_EQ(servo.set_target(vpHomogeneousMatrix(0, 0, 0.01, M_PI + 1.0, 0, 0)), ServoStatus::kInvalidTarget);
  EXPECT_EQ(servo.set_target(facing(0.3)), ServoStatus::kRunning);
  EXPECT_EQ(servo.tick(measure(kStart, test_camera())).status, ServoStatus::kRunning);
}

// Random garbage: sizes, NaNs, infinities, huge values. Never a throw (tick is noexcept, a
// throw would terminate), never a non-finite or over-limit command.
TEST(VisualServoArm, FuzzedInputsNeverCrashOrCommandWildly) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 9);
  auto garbage = [&]() {
    switch (pick(rng)) {
      case 0: return kNaN;
      case 1: return HUGE_VAL;
      case 2: return -1e300;
      default: return u(rng);
    }
  };
  for (ServoScheme scheme : {ServoScheme::kIbvs, ServoScheme::kPbvs}) {
    for (CameraMounting mounting : {CameraMounting::kEyeInHand, CameraMounting::kEyeToHand}) {
      ServoConfig c;
      c.scheme = scheme;
      c.mounting = mounting;
      c.tag_size = internal::kTagSize;
      VisualServo servo(c, test_camera());
      servo.set_target(facing(0.3));
      for (int k = 0; k < 2000; ++k) {
        ServoInput in = measure(kStart * vpHomogeneousMatrix(0.01 * u(rng), 0.01 * u(rng), 0, 0, 0, u(rng)), test_camera());
        in.c_M_e = in.c_M_t;
        const int what = pick(rng);
        if (what == 0) in.corners_px[static_cast<std::size_t>(pick(rng) % 4)].set_u(garbage());
        if (what == 1) in.c_M_t[static_cast<unsigned int>(pick(rng) % 3)][static_cast<unsigned int>(pick(rng) % 4)] = garbage();
        if (what == 2) in.e_J_e.resize(static_cast<unsigned int>(pick(rng)), static_cast<unsigned int>(pick(rng)));
        if (what == 3) in.e_J_e[static_cast<unsigned int>(pick(rng) % 6)][static_cast<unsigned int>(pick(rng) % 6)] = garbage();
        if (what == 4) in.c_M_e[0][3] = garbage();
        if (what == 5) {
          in.q.resize(6);
          in.q_min.resize(6);
          in.q_max.resize(6);
          for (unsigned int i = 0; i < 6; ++i) {
            in.q[i] = 2 * u(rng);
            in.q_min[i] = -1 + 0.1 * u(rng);
            in.q_max[i] = 1 + 0.1 * u(rng);
          }
          in.q[static_cast<unsigned int>(pick(rng) % 6)] = garbage();
        }
        if (what == 6) in.corner_visible[static_cast<std::size_t>(pick(rng) % 4)] = false;
        const ServoResult r = servo.tick(in);
        ASSERT_TRUE(all_finite(r.qdot)) << k;
        ASSERT_LE(max_abs(r.qdot), c.max_joint_velocity * (1 + 1e-12)) << k;
      }
    }
  }
}

}  // namespace
}  // namespace vbc::control
