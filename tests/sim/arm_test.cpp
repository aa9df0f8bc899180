// The Simbody arm built from the bundled URDF, against an independent forward-kinematics
// chain written here from the URDF (urdfdom + ViSP, no Simbody), and its joint control.

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <visp3/core/vpThetaUVector.h>

#include "vbc/sim/world.hpp"

namespace vbc::sim {
namespace {

const std::string kUrdf = std::string(VBC_ASSETS_DIR) + "/arm/vbc_arm.urdf";

SimConfig arm_only() {
  SimConfig c;
  c.arm.urdf_path = kUrdf;
  c.arm.w_M_b = vpHomogeneousMatrix(0.05, -0.02, 0.0, 0, 0, 0.3);  // a non-trivial base pose
  return c;
}

vpHomogeneousMatrix origin(const urdf::Pose& p) {
  vpHomogeneousMatrix M;
  M.buildFrom(vpTranslationVector(p.position.x, p.position.y, p.position.z),
              vpQuaternionVector(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w));
  return M;
}

// b_M_e by walking the URDF chain: each joint's origin, then its rotation about its axis.
vpHomogeneousMatrix urdf_fk(const urdf::ModelInterface& model, const std::string& tip,
                            const vpColVector& q) {
  std::vector<urdf::JointConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr l = model.getLink(tip); l && l->parent_joint;
       l = l->getParent()) {
    chain.insert(chain.begin(), l->parent_joint);
  }
  vpHomogeneousMatrix M;
  unsigned i = 0;
  for (const auto& j : chain) {
    M = M * origin(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      const double n = std::sqrt(j->axis.x * j->axis.x + j->axis.y * j->axis.y +
                                 j->axis.z * j->axis.z);  // URDF axes need not be unit
      const double a = q[i++] / n;
      M = M * vpHomogeneousMatrix(vpTranslationVector(0, 0, 0),
                                  vpThetaUVector(j->axis.x * a, j->axis.y * a, j->axis.z * a));
    }
  }
  return M;
}

class ArmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = urdf::parseURDFFile(kUrdf);
    ASSERT_TRUE(model_);
  }
  urdf::ModelInterfaceSharedPtr model_;
};

TEST_F(ArmTest, HasSixJointsAndUrdfLimits) {
  World world(arm_only());
  const ArmInterface& arm = world.arm();
  ASSERT_EQ(arm.dof(), 6u);
  EXPECT_DOUBLE_EQ(arm.limits().q_min[2], model_->getJoint("elbow_joint")->limits->lower);
  EXPECT_DOUBLE_EQ(arm.limits().torque_max[0],
                   model_->getJoint("shoulder_pan_joint")->limits->effort);
  EXPECT_DOUBLE_EQ(arm.limits().qdot_max[5], model_->getJoint("wrist_3_joint")->limits->velocity);
  EXPECT_NEAR(arm.gripper_max_opening(), 2 * model_->getJoint("left_finger_joint")->limits->upper,
              1e-12);
  // Reach (shoulder to flange, stretched) of the scaled UR5: 0.6 to 0.7 m.
  EXPECT_GT(world.reach(), 0.6);
  EXPECT_LT(world.reach(), 0.7);
}

TEST_F(ArmTest, ForwardKinematicsAndJacobianMatchAnIndependentChain) {
  World world(arm_only());
  const std::vector<std::vector<double>> postures = {
      {0, 0, 0, 0, 0, 0}, {0.3, -0.7, 1.2, -0.4, 0.8, -1.1}, {-1.9, 0.5, -2.0, 2.4, -0.3, 2.9}};
  for (const auto& p : postures) {
    vpColVector q(6);
    for (unsigned i = 0; i < 6; ++i) q[i] = p[i];
    world.set_arm_configuration(q);
    const vpHomogeneousMatrix b_M_e = world.arm().b_M_e();
    const vpHomogeneousMatrix ref = urdf_fk(*model_, "flange", q);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(b_M_e[r][c], ref[r][c], 1e-9) << r << "," << c;
    }
    EXPECT_NEAR((world.w_M_b().inverse() * world.w_M_e())[0][3], ref[0][3], 1e-9);
    // e_J_e by central differences of the chain: v = e_R_b d(b_t_e)/dq, [w]x = R^T dR/dq.
    const vpMatrix J = world.arm().e_J_e();
    ASSERT_EQ(J.getRows(), 6u);
    ASSERT_EQ(J.getCols(), 6u);
    const double h = 1e-6;
    for (unsigned j = 0; j < 6; ++j) {
      vpColVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const vpHomogeneousMatrix Mp = urdf_fk(*model_, "flange", qp);
      const vpHomogeneousMatrix Mm = urdf_fk(*model_, "flange", qm);
      const vpRotationMatrix R = ref.getRotationMatrix();
      const vpColVector dt = (vpColVector(Mp.getTranslationVector()) -
                              vpColVector(Mm.getTranslationVector())) / (2 * h);
      const vpColVector v = vpMatrix(R.t()) * dt;
      const vpMatrix dR = (vpMatrix(Mp.getRotationMatrix()) - vpMatrix(Mm.getRotationMatrix())) /
                          (2 * h);
      const vpMatrix W = vpMatrix(R.t()) * dR;
      const double w[3] = {W[2][1], W[0][2], W[1][0]};
      for (unsigned r = 0; r < 3; ++r) {
        EXPECT_NEAR(J[r][j], v[r], 1e-6) << "v row " << r << " joint " << j;
        EXPECT_NEAR(J[r + 3][j], w[r], 1e-6) << "w row " << r << " joint " << j;
      }
    }
  }
}

TEST_F(ArmTest, CameraPoseComesFromTheUrdf) {
  World world(arm_only());
  const vpHomogeneousMatrix e_M_c = world.arm().e_M_c();
  vpHomogeneousMatrix ref = origin(model_->getJoint("camera_joint")->parent_to_joint_origin_transform);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(e_M_c[r][c], ref[r][c], 1e-12);
  }
}

TEST_F(ArmTest, GravityCompensationHoldsAPostureWithZeroCommand) {
  World world(arm_only());
  vpColVector q(6);
  const double p[6] = {0.4, 0.9, 0.6, -1.2, -1.5708, 0.3};  // arm reaching out, loaded
  for (unsigned i = 0; i < 6; ++i) q[i] = p[i];
  world.set_arm_configuration(q);
  ASSERT_EQ(world.arm().command(vpColVector(6, 0.0), world.arm().gripper_opening()),
            CommandStatus::kOk);
  const vpTranslationVector t0 = world.w_M_tcp().getTranslationVector();
  world.step(5.0);
  const vpTranslationVector t1 = world.w_M_tcp().getTranslationVector();
  EXPECT_LT((t1 - t0).frobeniusNorm(), 1e-3);
  EXPECT_LT((world.arm().q() - q).frobeniusNorm(), 1e-3);
}

TEST_F(ArmTest, TracksCommandedJointVelocities) {
  World world(arm_only());
  vpColVector qdot(6);
  const double v[6] = {0.3, -0.2, 0.25, 0.4, -0.5, 0.6};
  for (unsigned i = 0; i < 6; ++i) qdot[i] = v[i];
  const vpColVector q0 = world.arm().q();
  const double dt = 1.0 / 100;
  double worst = 0;
  for (int k = 1; k <= 100; ++k) {
    ASSERT_EQ(world.arm().command(qdot, 0.08), CommandStatus::kOk);
    world.step(dt);
    // After the initial transient, joint positions follow q0 + qdot t within a few mrad.
    if (k > 30) worst = std::max(worst, (world.arm().q() - (q0 + qdot * (k * dt))).getMaxValue());
    if (k > 30) worst = std::max(worst, -(world.arm().q() - (q0 + qdot * (k * dt))).getMinValue());
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_LT((world.arm().qdot() - qdot).frobeniusNorm(), 0.05);
}

TEST_F(ArmTest, CommandOutsideTheLimitsIsClampedOrRejected) {
  World world(arm_only());
  EXPECT_EQ(world.arm().command(vpColVector(5, 0.0), 0.0), CommandStatus::kRejected);
  vpColVector fast(6, 0.0);
  fast[0] = 100;
  EXPECT_EQ(world.arm().command(fast, 0.0), CommandStatus::kClamped);
  EXPECT_EQ(world.arm().command(vpColVector(6, 0.0), 0.5), CommandStatus::kClamped);
  vpColVector bad(6, 0.0);
  bad[2] = std::nan("");
  EXPECT_EQ(world.arm().command(bad, 0.0), CommandStatus::kRejected);
}

TEST_F(ArmTest, GripperFollowsItsOpeningCommand) {
  World world(arm_only());
  world.arm().command(vpColVector(6, 0.0), 0.03);
  world.step(1.0);
  EXPECT_NEAR(world.arm().gripper_opening(), 0.03, 1e-3);
}

// The right finger mimics the left (multiplier 1, opposite axes): it is drawn mirrored,
// each finger moving half the opening change along the pads' axis, in opposite directions.
TEST_F(ArmTest, TheMimicFingerIsDrawnMirroringTheDrivenOne) {
  World world(arm_only());
  world.arm().command(vpColVector(6, 0.0), 0.02);
  world.step(1.0);
  const double open0 = world.arm().gripper_opening();
  const std::vector<Visual> before = world.visuals();
  world.arm().command(vpColVector(6, 0.0), 0.06);
  world.step(1.0);
  const double open1 = world.arm().gripper_opening();
  const std::vector<Visual> after = world.visuals();
  ASSERT_EQ(before.size(), after.size());
  ASSERT_GT(open1 - open0, 0.03);
  // The pads' axis: the TCP frame's x (the URDF's finger axis, in the hand).
  const vpHomogeneousMatrix w_M_tcp = world.w_M_tcp();
  const vpColVector x_w = w_M_tcp.getRotationMatrix().getCol(0);
  std::vector<double> moved;
  for (std::size_t k = 0; k < before.size(); ++k) {
    const vpColVector d = after[k].w_M_v.getTranslationVector() - before[k].w_M_v.getTranslationVector();
    if (d.frobeniusNorm() < 1e-6) continue;
    const double along = vpColVector::dotProd(d, x_w);
    EXPECT_NEAR(d.frobeniusNorm(), std::abs(along), 1e-4) << "visual " << k << " moved off the pads' axis";
    moved.push_back(along);
  }
  int left = 0, right = 0;  // the arm holds still: only finger visuals move
  for (const double a : moved) {
    EXPECT_NEAR(std::abs(a), 0.5 * (open1 - open0), 1e-4);
    (a > 0 ? left : right) += 1;
  }
  EXPECT_GE(left, 1);
  EXPECT_EQ(left, right);
}

TEST(UrdfLoader, HandlesContinuousPrismaticFixedAndMeshVisuals) {
  const std::string urdf = std::string(VBC_TESTDATA_DIR) + "/sim/mesh_arm.urdf";
  SimConfig c;
  c.arm.urdf_path = urdf;
  c.arm.kp = {20, 20};
  c.arm.kd = {1, 1};
  c.arm.q_initial = {0.4, -0.7};
  World world(c);
  ASSERT_EQ(world.arm().dof(), 2u);
  EXPECT_TRUE(std::isinf(world.arm().limits().q_max[0]));  // continuous
  EXPECT_DOUBLE_EQ(world.arm().limits().q_max[1], 2.0);
  EXPECT_NEAR(world.arm().gripper_max_opening(), 0.06, 1e-12);
  // FK through rpy origins and a skew axis, against the chain written above.
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf);
  vpColVector q(2);
  q[0] = 0.4;
  q[1] = -0.7;
  const vpHomogeneousMatrix ref = urdf_fk(*model, "flange", q);
  const vpHomogeneousMatrix b_M_e = world.arm().b_M_e();
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(b_M_e[r][k], ref[r][k], 1e-9);
  }
  // The tetrahedron: 4 faces, scaled by 0.1, red.
  int meshes = 0;
  for (const Visual& v : world.visuals()) {
    if (v.kind != Visual::Kind::kMesh) continue;
    ++meshes;
    ASSERT_TRUE(v.mesh);
    EXPECT_EQ(v.mesh->triangles.size(), 12u);
    EXPECT_DOUBLE_EQ(v.a, 0.1);
    EXPECT_DOUBLE_EQ(v.color[0], 1.0);
    EXPECT_DOUBLE_EQ(v.color[1], 0.0);
  }
  EXPECT_EQ(meshes, 1);
}

}  // namespace
}  // namespace vbc::sim
