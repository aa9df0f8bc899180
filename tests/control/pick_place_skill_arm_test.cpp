// PickPlaceSkill driving a kinematic 6R arm written here: UR5 Denavit-Hartenberg parameters
// scaled by 0.75 (as the bundled URDF), e_J_e from the geometric Jacobian, joint limits, the
// URDF's wrist camera and TCP offsets. Joints integrate the commanded velocities exactly;
// observations come from forward kinematics and a perfect tag detector (inside the image only).

#include "vbc/control/pick_place_skill.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpMeterPixelConversion.h>

#include "servo_test_util.hpp"

namespace vbc::control {
namespace {

using internal::max_abs;
using internal::test_camera;

constexpr double kPeriod = 0.04;
constexpr double kTag = 0.03, kBinTag = 0.06, kBoxHeight = 0.05, kBoxWidth = 0.04;
const vpHomogeneousMatrix kEMc(0.0, -0.06, 0.03, -0.2, 0.0, 0.0);
const vpHomogeneousMatrix kEMg(0.0, 0.0, 0.15, 0.0, 0.0, 0.0);

// UR5 DH (ur_description), lengths scaled by 0.75.
constexpr double kD[6] = {0.75 * 0.089159, 0, 0, 0.75 * 0.10915, 0.75 * 0.09465, 0.75 * 0.0823};
constexpr double kA[6] = {0, 0.75 * -0.425, 0.75 * -0.39225, 0, 0, 0};
constexpr double kAlpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};

// Frames 0..6 of the chain at q (frame 6 = flange).
std::array<vpHomogeneousMatrix, 7> chain(const vpColVector& q) {
  std::array<vpHomogeneousMatrix, 7> T;
  for (unsigned int i = 0; i < 6; ++i) {
    const double ct = std::cos(q[i]), st = std::sin(q[i]);
    const double ca = std::cos(kAlpha[i]), sa = std::sin(kAlpha[i]);
    vpHomogeneousMatrix A;
    A[0][0] = ct; A[0][1] = -st * ca; A[0][2] = st * sa;  A[0][3] = kA[i] * ct;
    A[1][0] = st; A[1][1] = ct * ca;  A[1][2] = -ct * sa; A[1][3] = kA[i] * st;
    A[2][0] = 0;  A[2][1] = sa;       A[2][2] = ca;       A[2][3] = kD[i];
    T[i + 1] = T[i] * A;
  }
  return T;
}

// e_J_e: rows [v; w] of the flange twist in the flange frame.
vpMatrix flange_jacobian(const vpColVector& q) {
  const auto T = chain(q);
  const vpTranslationVector pe = T[6].getTranslationVector();
  vpMatrix J_b(6, 6);
  for (unsigned int i = 0; i < 6; ++i) {
    const double z[3] = {T[i][0][2], T[i][1][2], T[i][2][2]};
    const vpTranslationVector d = pe - T[i].getTranslationVector();
    J_b[0][i] = z[1] * d[2] - z[2] * d[1];
    J_b[1][i] = z[2] * d[0] - z[0] * d[2];
    J_b[2][i] = z[0] * d[1] - z[1] * d[0];
    J_b[3][i] = z[0];
    J_b[4][i] = z[1];
    J_b[5][i] = z[2];
  }
  const vpMatrix Rt = vpMatrix(T[6].getRotationMatrix().t());
  vpMatrix J(6, 6);
  J.insert(Rt * J_b.extract(0, 0, 3, 6), 0, 0);
  J.insert(Rt * J_b.extract(3, 0, 3, 6), 3, 0);
  return J;
}

TagView view(const vpHomogeneousMatrix& c_M_t, double size) {
  TagView v;
  v.c_M_t = c_M_t;
  v.visible = true;
  const double h = size / 2;
  std::array<vpPoint, 4> pts = {vpPoint(-h, -h, 0), vpPoint(h, -h, 0), vpPoint(h, h, 0), vpPoint(-h, h, 0)};
  for (std::size_t i = 0; i < 4; ++i) {
    pts[i].track(c_M_t);
    if (pts[i].get_Z() < 0.02) v.visible = false;
    vpMeterPixelConversion::convertPoint(test_camera(), pts[i].get_x(), pts[i].get_y(), v.corners_px[i]);
    const auto& p = v.corners_px[i];
    if (p.get_u() < 0 || p.get_u() > 639 || p.get_v() < 0 || p.get_v() > 479) v.visible = false;
  }
  return v;
}

TEST(PickPlaceSkillArm, KinematicSixJointArmPicksAndPlaces) {
  const vpColVector q_min = vpColVector(6, -2 * M_PI), q_max = vpColVector(6, 2 * M_PI);
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  int successes = 0;
  const int episodes = 30;
  for (int ep = 0; ep < episodes; ++ep) {
    vpColVector q(6);
    const double q0[6] = {0.3 * u(rng), -1.3 + 0.1 * u(rng), 1.6 + 0.1 * u(rng), -1.87, -M_PI / 2, 0.2 * u(rng)};
    for (unsigned int i = 0; i < 6; ++i) q[i] = q0[i];
    vpColVector q_lim_max = q_max, q_lim_min = q_min;
    q_lim_max[2] = M_PI;  // elbow as the URDF: +-pi
    q_lim_min[2] = -M_PI;
    // Object on the table under the TCP's approach axis at start, a few cm off, random yaw.
    const vpHomogeneousMatrix b_M_g0 = chain(q)[6] * kEMg;
    ASSERT_LT(b_M_g0[2][2], -0.9);  // pointing down
    const double s = (kBoxHeight - b_M_g0[2][3]) / b_M_g0[2][2];
    vpHomogeneousMatrix b_M_o(b_M_g0[0][3] + s * b_M_g0[0][2] + 0.03 * u(rng),
                              b_M_g0[1][3] + s * b_M_g0[1][2] + 0.03 * u(rng), kBoxHeight / 2, 0, 0,
                              M_PI * u(rng));
    // Bin tag on the table, a base turn of ~1 rad away; place point beside it.
    const double turn = 1.0 + 0.2 * u(rng), r = std::hypot(b_M_o[0][3], b_M_o[1][3]);
    const double a = std::atan2(b_M_o[1][3], b_M_o[0][3]) + turn;
    const vpHomogeneousMatrix b_M_k(r * std::cos(a), r * std::sin(a), 0.0, 0, 0, a + M_PI * u(rng));
    SkillTask task;
    task.grasp_height = -kBoxHeight / 2;
    task.tag_M_place = vpHomogeneousMatrix(0.0, 0.08, 0.0, 0, 0, 0);

    SkillConfig config;
    config.servo.tag_size = kTag;
    config.servo.period = kPeriod;
    config.bin_tag_size = kBinTag;
    PickPlaceSkill skill(config, test_camera(), kEMc, kEMg);
    skill.set_task(task);

    Phase phase = Phase::kApproach;
    bool holding = false, finished = false, failed = false;
    double opening = 0.08;
    vpHomogeneousMatrix e_M_o, g_M_o_grasp;
    vpColVector prev(6, 0.0);
    for (int k = 0; k < 6000 && !finished && !failed; ++k) {
      const auto T = chain(q);
      const vpHomogeneousMatrix b_M_e = T[6];
      const vpHomogeneousMatrix c_M_b = (b_M_e * kEMc).inverse();
      SkillObservation obs;
      obs.target = view(c_M_b * b_M_o * vpHomogeneousMatrix(0, 0, kBoxHeight / 2, 0, 0, 0), kTag);
      obs.bin = view(c_M_b * b_M_k, kBinTag);
      obs.b_M_bin = b_M_k;  // a scene camera's estimates
      if (!holding) obs.b_M_target = b_M_o * vpHomogeneousMatrix(0, 0, kBoxHeight / 2, 0, 0, 0);
      obs.gripper_opening = opening;
      obs.holding = holding;
      obs.q = q;
      obs.qdot = prev;
      obs.q_min = q_lim_min;
      obs.q_max = q_lim_max;
      obs.e_J_e = flange_jacobian(q);
      obs.b_M_e = b_M_e;
      const SkillCommand cmd = skill.tick(obs, phase);
      ASSERT_TRUE(internal::all_finite(cmd.qdot));
      ASSERT_LE(max_abs(cmd.qdot - prev), config.servo.max_joint_acceleration * kPeriod * (1 + 1e-9));
      prev = cmd.qdot;
      q += cmd.qdot * kPeriod;
      for (unsigned int i = 0; i < 6; ++i) {
        ASSERT_GE(q[i], q_lim_min[i]);
        ASSERT_LE(q[i], q_lim_max[i]);
      }
      // gripper and object
      opening += std::clamp(cmd.gripper - opening, -0.2 * kPeriod, 0.2 * kPeriod);
      const vpHomogeneousMatrix b_M_e1 = chain(q)[6];
      const vpHomogeneousMatrix g_M_o = (b_M_e1 * kEMg).inverse() * b_M_o;
      if (!holding && opening <= kBoxWidth && cmd.gripper < kBoxWidth &&
          std::fabs(g_M_o[0][3]) < 0.01 && std::fabs(g_M_o[1][3]) < 0.01 && std::fabs(g_M_o[2][3]) < 0.015) {
        holding = true;
        e_M_o = b_M_e1.inverse() * b_M_o;
        g_M_o_grasp = g_M_o;
      }
      if (holding) {
        opening = std::max(opening, kBoxWidth);
        b_M_o = b_M_e1 * e_M_o;
        if (cmd.gripper > kBoxWidth + 0.005) {
          holding = false;
          b_M_o[2][3] = kBoxHeight / 2;
        }
      }
      if (cmd.status == SkillStatus::kFailed) {
        failed = true;
        ADD_FAILURE() << "episode " << ep << ": " << phase_name(phase) << " " << failure_name(cmd.failure);
      } else if (cmd.status == SkillStatus::kPhaseDone) {
        const auto next = next_phase(phase);
        if (next) phase = *next; else finished = true;
      }
    }
    const vpHomogeneousMatrix b_M_p = b_M_k * task.tag_M_place;
    const double place_error = std::hypot(b_M_o[0][3] - b_M_p[0][3], b_M_o[1][3] - b_M_p[1][3]);
    EXPECT_TRUE(finished) << "episode " << ep << " stuck in " << phase_name(phase);
    EXPECT_LT(g_M_o_grasp.getTranslationVector().frobeniusNorm(), 0.005) << "episode " << ep;
    EXPECT_LT(place_error, 0.01) << "episode " << ep;
    successes += finished && place_error < 0.01;
  }
  EXPECT_EQ(successes, episodes);
}

TEST(PickPlaceSkillArm, JacobianMatchesFiniteDifferencesOfTheKinematics) {
  // The test's own arm model must be right for the test above to mean anything.
  vpColVector q(6);
  const double q0[6] = {0.2, -1.2, 1.5, -1.8, -1.4, 0.3};
  for (unsigned int i = 0; i < 6; ++i) q[i] = q0[i];
  const vpMatrix J = flange_jacobian(q);
  const vpHomogeneousMatrix T0 = chain(q)[6];
  for (unsigned int j = 0; j < 6; ++j) {
    vpColVector dq(6, 0.0);
    dq[j] = 1e-7;
    const vpHomogeneousMatrix e_M_e1 = T0.inverse() * chain(q + dq)[6];
    const vpColVector twist = vpExponentialMap::inverse(e_M_e1, 1.0) / 1e-7;
    for (unsigned int i = 0; i < 6; ++i) EXPECT_NEAR(J[i][j], twist[i], 1e-5) << i << "," << j;
  }
}

}  // namespace
}  // namespace vbc::control
