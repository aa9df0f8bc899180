// FallenObjectSearch (app/loop/fallen_object_search.hpp): the viewpoints are checked against
// their definition (distance, line of sight, elevation, azimuth, least turn), and the tour is
// run on the simulated arm, whose own forward kinematics (the world's camera pose) says
// whether each viewpoint was reached, within the command limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <visp3/core/vpThetaUVector.h>

#include <visp3/core/vpMeterPixelConversion.h>

#include "vbc/app/loop/fallen_object_search.hpp"
#include "vbc/control/desired_pose.hpp"
#include "vbc/sim/world.hpp"

namespace {

using namespace vbc;

// A camera straight above the point, looking down (x along the base's x).
vpHomogeneousMatrix looking_down(const vpTranslationVector& above) {
  return vpHomogeneousMatrix(above, vpRotationMatrix(vpThetaUVector(M_PI, 0, 0)));
}

vpColVector column(const vpHomogeneousMatrix& M, unsigned int j) {
  vpColVector c(3);
  for (unsigned int i = 0; i < 3; ++i) c[i] = M[i][j];
  return c;
}

TEST(FallenSearchViewpoints, EachLooksAtThePointFromItsDistanceElevationAndAzimuth) {
  const app::FallenSearchConfig config;
  const vpTranslationVector p(0.40, 0.10, 0.0);
  const auto goals = app::fallen_search_viewpoints(p, looking_down({0.4, 0.1, 0.3}), config);
  ASSERT_EQ(goals.size(), config.viewpoints.size());
  const double toward_base = std::atan2(-p[1], -p[0]);
  for (std::size_t k = 0; k < goals.size(); ++k) {
    const vpTranslationVector eye = goals[k].getTranslationVector();
    const vpTranslationVector d = p - eye;
    EXPECT_NEAR(d.frobeniusNorm(), config.view_distance, 1e-9) << k;
    const vpColVector z = column(goals[k], 2);
    EXPECT_NEAR((z[0] * d[0] + z[1] * d[1] + z[2] * d[2]) / config.view_distance, 1.0, 1e-9) << k;
    EXPECT_NEAR(std::asin((eye[2] - p[2]) / config.view_distance), config.viewpoints[k].elevation, 1e-9) << k;
    const double azimuth = std::atan2(eye[1] - p[1], eye[0] - p[0]) - toward_base;
    EXPECT_NEAR(std::remainder(azimuth - config.viewpoints[k].azimuth, 2 * M_PI), 0.0, 1e-9) << k;
  }
}

TEST(FallenSearchViewpoints, EachTurnsOnlyAsMuchAsItsLineOfSightDoes) {
  // The least rotation taking one optical axis onto another is the angle between them: any
  // extra turn about the line of sight would add to it.
  const vpHomogeneousMatrix from = looking_down({0.3, -0.1, 0.35});
  const auto goals = app::fallen_search_viewpoints({0.45, -0.05, 0.0}, from, app::FallenSearchConfig{});
  vpHomogeneousMatrix before = from;
  for (const vpHomogeneousMatrix& g : goals) {
    const vpColVector a = column(before, 2), b = column(g, 2);
    const double between = std::acos(std::clamp(vpColVector::dotProd(a, b), -1.0, 1.0));
    EXPECT_NEAR(control::rotation_angle(before.inverse() * g), between, 1e-9);
    before = g;
  }
}

TEST(FallenSearchConfig, RejectsAnEmptyTourANegativeDistanceAndAViewStraightDown) {
  app::FallenSearchConfig c;
  c.viewpoints.clear();
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.view_distance = -0.1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.viewpoints.push_back({0.0, M_PI / 2});
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(TablePointBelow, IsTheWorldPointStraightBelowTheTcpOnTheTable) {
  // A tilted, shifted base: the point below is found in the world, then expressed in the base.
  const vpHomogeneousMatrix w_M_b(0.1, -0.2, 0.05, 0.1, -0.05, 0.7);
  const vpHomogeneousMatrix b_M_tcp(0.35, 0.1, 0.25, M_PI, 0, 0.3);
  const vpTranslationVector b_p = app::table_point_below(w_M_b, b_M_tcp);
  const vpHomogeneousMatrix w_M_tcp = w_M_b * b_M_tcp;
  const vpColVector w_p = w_M_b * vpColVector({b_p[0], b_p[1], b_p[2], 1.0});
  EXPECT_NEAR(w_p[0], w_M_tcp[0][3], 1e-12);
  EXPECT_NEAR(w_p[1], w_M_tcp[1][3], 1e-12);
  EXPECT_NEAR(w_p[2], 0.0, 1e-12);
}

TEST(SightFallenObject, ACanLyingOnItsSideSeenByTheWristCameraIsGraspedAtItsCentre) {
  // The tag on the side of a can lying at `centre`, its normal level at `heading`; its corners
  // projected into a wrist camera 0.28 m away at 45 degrees, as a detector would give them.
  sim::ObjectConfig can;
  can.shape = sim::ObjectShape::kCylinder;
  can.size = {0.05, 0.0, 0.07};
  sim::TagConfig tag;
  tag.family = "tag36h11";
  tag.id = 2;
  tag.size = 0.03;
  const double heading = 0.5;
  const vpTranslationVector centre(0.40, 0.05, 0.025);
  const vpTranslationVector at = centre + vpTranslationVector(0.035 * std::cos(heading), 0.035 * std::sin(heading), 0);
  vpHomogeneousMatrix w_M_t = vpHomogeneousMatrix(0, 0, 0, 0, 0, heading) * vpHomogeneousMatrix(0, 0, 0, 0, M_PI / 2, 0);
  for (unsigned i = 0; i < 3; ++i) w_M_t[i][3] = at[i];
  app::FallenSearchConfig config;
  const double toward_base = std::atan2(-at[1], -at[0]);
  config.viewpoints = {{heading - toward_base, 0.785}};  // on the side the tag faces
  const vpHomogeneousMatrix w_M_c = app::fallen_search_viewpoints(at, looking_down({0.4, 0.05, 0.3}), config)[0];
  const vpCameraParameters cam(280, 280, 160, 120);
  perception::TagDetection d;
  d.id = 2;
  const std::array<vpPoint, 4> corners = control::tag_corners(tag.size);
  for (std::size_t k = 0; k < 4; ++k) {
    vpPoint p = corners[k];
    p.changeFrame(w_M_c.inverse() * w_M_t);
    p.projection();
    vpMeterPixelConversion::convertPoint(cam, p.get_x(), p.get_y(), d.corners[k]);
  }
  perception::TagDetection other = d;
  other.id = 3;
  EXPECT_FALSE(app::sight_fallen_object({other}, tag, can, cam, w_M_c).has_value()) << "another tag";
  const auto seen = app::sight_fallen_object({other, d}, tag, can, cam, w_M_c);
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->detection.id, 2);
  EXPECT_NEAR(seen->w_M_t[0][3], at[0], 1e-3);
  EXPECT_NEAR(seen->w_M_t[1][3], at[1], 1e-3);
  EXPECT_NEAR(seen->w_M_t[2][2], 1.0, 1e-9);  // levelled: z up
  ASSERT_TRUE(seen->lying.has_value());
  EXPECT_NEAR(seen->lying->w_M_top[0][3], centre[0], 2e-3);
  EXPECT_NEAR(seen->lying->w_M_top[1][3], centre[1], 2e-3);
}

TEST(FallenObjectSearch, TheArmReachesEveryViewpointAroundAPointInFrontWithinTheLimits) {
  sim::SimConfig cell;
  cell.arm.urdf_path = std::string(VBC_ASSETS_DIR) + "/arm/vbc_arm.urdf";
  sim::World world(cell);
  vpColVector q(6);
  const double q0[] = {0, 0, 1.3, 0.27, -1.5708, 0};  // sort3's start: flange down
  for (unsigned int i = 0; i < 6; ++i) q[i] = q0[i];
  world.set_arm_configuration(q);
  sim::ArmInterface& arm = world.arm();

  control::SkillConfig skill;
  app::FallenSearchConfig config;
  app::FallenObjectSearch search(skill, arm.e_M_c(), config);
  const vpTranslationVector point(0.40, 0.05, 0.0);  // sort3's objects' area, base = world
  search.start(point, arm, vpColVector(6, 0.0));
  const std::vector<vpHomogeneousMatrix> goals = search.tour();
  ASSERT_EQ(goals.size(), config.viewpoints.size());
  ASSERT_TRUE(search.active());

  const double period = 1.0 / 30;
  std::vector<double> closest(goals.size(), 1e9);
  vpColVector before(6, 0.0);
  double worst_speed = 0, worst_acceleration = 0;
  int ticks = 0;
  while (search.active() && ticks < 1000) {
    const std::size_t k = search.viewpoint();
    const vpColVector qdot = search.tick(arm, period);
    for (unsigned int i = 0; i < 6; ++i) {
      worst_speed = std::max(worst_speed, std::fabs(qdot[i]));
      worst_acceleration = std::max(worst_acceleration, std::fabs(qdot[i] - before[i]) / period);
    }
    before = qdot;
    ASSERT_NE(arm.command(qdot, 0.08), sim::CommandStatus::kRejected);
    world.step(period);
    ++ticks;
    const vpHomogeneousMatrix b_M_c = world.w_M_b().inverse() * world.w_M_c();
    closest[k] = std::min(closest[k], (b_M_c.getTranslationVector() - goals[k].getTranslationVector()).frobeniusNorm());
  }
  EXPECT_FALSE(search.active()) << "the tour ends";
  for (std::size_t k = 0; k < goals.size(); ++k) EXPECT_LT(closest[k], config.arrived_m) << "viewpoint " << k;
  EXPECT_LE(worst_speed, skill.servo.max_joint_velocity + 1e-9);
  EXPECT_LE(worst_acceleration, skill.servo.max_joint_acceleration + 1e-6);
  // Once over: it brakes to a stop.
  vpColVector qdot = search.tick(arm, period);
  for (int i = 0; i < 200; ++i) qdot = search.tick(arm, period);
  EXPECT_LT(qdot.frobeniusNorm(), 1e-12);
}

}  // namespace
