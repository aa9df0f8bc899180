// lying_grasp (app/loop/lying_object.hpp): a box or a can lying on its side is told from an
// upright one by its tag's height, and its grasp comes from its geometry: the expectations are
// the centre, top and pad axis computed by hand from the object's size and the tag's pose.
#include <gtest/gtest.h>

#include <cmath>

#include <visp3/core/vpThetaUVector.h>

#include "vbc/app/loop/lying_object.hpp"

namespace {

using namespace vbc;

// A camera 1 m away looking down at 45 degrees onto the table.
vpHomogeneousMatrix w_M_c() {
  return vpHomogeneousMatrix(vpTranslationVector(1.0, 0.0, 0.8), vpRotationMatrix(vpThetaUVector(0, 0, -M_PI / 2))) *
         vpHomogeneousMatrix(vpTranslationVector(), vpRotationMatrix(vpThetaUVector(-3 * M_PI / 4, 0, 0)));
}

sim::ObjectConfig can() {
  sim::ObjectConfig o;
  o.shape = sim::ObjectShape::kCylinder;
  o.size = {0.05, 0.0, 0.07};  // diameter, unused, height (as the scenario reader fills it)
  return o;
}

sim::ObjectConfig cube() {
  sim::ObjectConfig o;
  o.shape = sim::ObjectShape::kBox;
  o.size = {0.04, 0.04, 0.04};
  return o;
}

// A tag at `centre` whose outward normal is horizontal at `heading` (its x straight up).
vpHomogeneousMatrix side_tag(const vpTranslationVector& centre, double heading) {
  const vpHomogeneousMatrix turn(0, 0, 0, 0, 0, heading);              // about the world's z
  const vpHomogeneousMatrix face(0, 0, 0, 0, M_PI / 2, 0);             // z from up to +x
  vpHomogeneousMatrix w_M_t = turn * face;
  for (unsigned i = 0; i < 3; ++i) w_M_t[i][3] = centre[i];
  return w_M_t;
}

perception::TagPose seen(const vpHomogeneousMatrix& w_M_t) {
  perception::TagPose pose;
  pose.c_M_t = w_M_c().inverse() * w_M_t;
  return pose;
}

TEST(LyingGrasp, ACanOnItsSideIsGraspedAcrossItsAxisAtItsCentre) {
  const double heading = 0.6;
  const vpTranslationVector centre(0.40, 0.10, 0.025);  // a lying can rests on its radius
  const vpTranslationVector tag = centre + vpTranslationVector(0.035 * std::cos(heading), 0.035 * std::sin(heading), 0);
  perception::TagPose pose = seen(side_tag(tag, heading));
  // IPPE's other solution, nearer the vertical, is not the one taken.
  pose.has_alternative = true;
  pose.alternative_c_M_t = w_M_c().inverse() * vpHomogeneousMatrix(tag[0], tag[1], tag[2], 0.3, 0, 0);
  const auto g = app::lying_grasp(can(), pose, w_M_c());
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->top_above_centre, 0.025, 1e-12);
  EXPECT_NEAR(g->w_M_top[0][3], centre[0], 1e-9);
  EXPECT_NEAR(g->w_M_top[1][3], centre[1], 1e-9);
  EXPECT_NEAR(g->w_M_top[2][3], 0.05, 1e-9);  // the can's top, a diameter above the table
  EXPECT_NEAR(g->w_M_top[2][2], 1.0, 1e-9);    // z up
  // The pads close across the axis: the virtual tag's x is perpendicular to the heading.
  EXPECT_NEAR(g->w_M_top[0][0] * std::cos(heading) + g->w_M_top[1][0] * std::sin(heading), 0.0, 1e-9);
  EXPECT_NEAR(g->half_extents[0], 0.025, 1e-12);
  EXPECT_NEAR(g->half_extents[1], 0.035, 1e-12);
  const control::SkillTask task = app::lying_pick_place_task(*g, sim::BinConfig{}, vpHomogeneousMatrix());
  EXPECT_TRUE(task.blind);
  EXPECT_NEAR(task.grasp_height, -0.025, 1e-12);
}

TEST(LyingGrasp, ABoxOnItsSideIsGraspedAcrossTheFacesItsTagNormalLeaves) {
  const double heading = -2.0;
  const vpTranslationVector centre(0.30, -0.15, 0.02);
  const vpTranslationVector tag = centre + vpTranslationVector(0.02 * std::cos(heading), 0.02 * std::sin(heading), 0);
  const auto g = app::lying_grasp(cube(), seen(side_tag(tag, heading)), w_M_c());
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->w_M_top[0][3], centre[0], 1e-9);
  EXPECT_NEAR(g->w_M_top[1][3], centre[1], 1e-9);
  EXPECT_NEAR(g->w_M_top[2][3], 0.04, 1e-9);
  EXPECT_NEAR(std::fabs(g->w_M_top[0][0] * std::cos(heading) + g->w_M_top[1][0] * std::sin(heading)), 1.0, 1e-9);
}

sim::ObjectConfig pen() {
  sim::ObjectConfig o;
  o.shape = sim::ObjectShape::kPen;
  o.size = {0.12, 0.034, 0};  // length, diameter
  return o;
}

TEST(LyingGrasp, APenRolledAboutItsLengthIsGraspedAcrossItFromAbove) {
  // Rolled a quarter turn: its tag faces sideways at its radius from the axis, which runs
  // perpendicular to the tag's normal; the pads close along the normal, across the pen.
  const double heading = 0.4;
  const vpTranslationVector centre(0.25, 0.30, 0.017);
  const vpTranslationVector tag = centre + vpTranslationVector(0.017 * std::cos(heading), 0.017 * std::sin(heading), 0);
  const auto g = app::lying_grasp(pen(), seen(side_tag(tag, heading)), w_M_c());
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->w_M_top[0][3], centre[0], 1e-9);
  EXPECT_NEAR(g->w_M_top[1][3], centre[1], 1e-9);
  EXPECT_NEAR(g->w_M_top[2][3], 0.034, 1e-9);  // its top, a diameter above the table
  EXPECT_NEAR(g->w_M_top[0][0] * std::cos(heading) + g->w_M_top[1][0] * std::sin(heading), 1.0, 1e-9);
  EXPECT_NEAR(g->half_extents[0], 0.017, 1e-12);  // across the pads: its radius
  EXPECT_NEAR(g->half_extents[1], 0.06, 1e-12);   // its half length
}

TEST(LyingGrasp, UprightObjectsAreNotLying) {
  // Upright: the tag on top, at the object's full height, facing up.
  EXPECT_FALSE(app::lying_grasp(can(), seen(vpHomogeneousMatrix(0.4, 0.1, 0.07, 0, 0, 0.3)), w_M_c()).has_value());
  EXPECT_FALSE(app::lying_grasp(cube(), seen(vpHomogeneousMatrix(0.4, 0.1, 0.04, 0, 0, 0.3)), w_M_c()).has_value());
  // Low but facing up (a normal more than 45 degrees off the horizontal): not sure, not lying.
  EXPECT_FALSE(app::lying_grasp(can(), seen(vpHomogeneousMatrix(0.4, 0.1, 0.025, 0.2, 0, 0)), w_M_c()).has_value());
  // A pen with its tag on top (at its diameter), and one rolled an eighth of a turn, whose
  // tag is still higher than at a sixth: grasped by the tag as usual.
  EXPECT_FALSE(app::lying_grasp(pen(), seen(vpHomogeneousMatrix(0.4, 0.1, 0.034, 0, 0, 0.3)), w_M_c()).has_value());
  const double roll = M_PI / 4;
  EXPECT_FALSE(app::lying_grasp(pen(),
                                seen(vpHomogeneousMatrix(0.4, 0.1 + 0.017 * std::sin(roll), 0.017 * (1 + std::cos(roll)),
                                                         -roll, 0, 0)),
                                w_M_c())
                   .has_value());
  // A sphere has no other side to lie on.
  sim::ObjectConfig ball;
  ball.shape = sim::ObjectShape::kSphere;
  ball.size = {0.04, 0, 0};
  EXPECT_FALSE(app::lying_grasp(ball, seen(side_tag(vpTranslationVector(0.4, 0.1, 0.02), 0.0)), w_M_c()).has_value());
}

// unseen_grasp: a fallen object whose tag faces the table, taken where the scene changed. The
// expectations are the resting heights of each shape on the side its tag leaves free.
TEST(UnseenGrasp, ACanStandsOnItsEndAndIsGraspedAtHalfItsHeight) {
  const auto g = app::unseen_grasp(can(), vpTranslationVector(0.3, -0.2, 0.0), 0.7);
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->w_M_top[0][3], 0.3, 1e-12);
  EXPECT_NEAR(g->w_M_top[1][3], -0.2, 1e-12);
  EXPECT_NEAR(g->w_M_top[2][3], 0.07, 1e-12);  // its top, its height above the table
  EXPECT_NEAR(g->w_M_top[2][2], 1.0, 1e-12);   // z up
  EXPECT_NEAR(std::atan2(g->w_M_top[1][0], g->w_M_top[0][0]), 0.7, 1e-12);  // the pads along the yaw given
  const control::SkillTask task = app::lying_pick_place_task(*g, sim::BinConfig{}, vpHomogeneousMatrix());
  EXPECT_TRUE(task.blind);
  EXPECT_NEAR(task.grasp_height, -0.035, 1e-12);  // the pads around its middle
  EXPECT_NEAR(g->half_extents[0], 0.025, 1e-12);
  EXPECT_NEAR(g->half_extents[2], 0.035, 1e-12);
}

TEST(UnseenGrasp, ABoxLiesOnALargerSideAndAPenIsNotGraspedBlind) {
  sim::ObjectConfig flat = cube();
  flat.size = {0.06, 0.04, 0.02};
  const auto g = app::unseen_grasp(flat, vpTranslationVector(0.35, 0.1, 0.0), -1.0);
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->w_M_top[2][3], 0.02, 1e-12);  // on its 6 x 4 cm side
  EXPECT_NEAR(g->top_above_centre, 0.01, 1e-12);
  // Its yaw is unknown: the held object may stick out its largest half size either way.
  EXPECT_NEAR(g->half_extents[0], 0.03, 1e-12);
  EXPECT_NEAR(g->half_extents[1], 0.03, 1e-12);
  const auto c = app::unseen_grasp(cube(), vpTranslationVector(0.35, 0.1, 0.0), 0.0);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->w_M_top[2][3], 0.04, 1e-12);
  // A pen lies along an axis the pads must close across, which nothing has measured.
  EXPECT_FALSE(app::unseen_grasp(pen(), vpTranslationVector(0.35, 0.1, 0.0), 0.0).has_value());
}

// unseen_grasp_yaw: beside a bin's wall the pads close along it; elsewhere along the line from
// the arm's base. The bin: 16 cm inside, 8 mm walls, centred at (0.12, -0.38), turned by 0.3.
TEST(UnseenGraspYaw, BesideABinWallThePadsCloseAlongItElseAlongTheLineFromTheBase) {
  sim::BinConfig bin;
  bin.inner_size = {0.16, 0.16};
  bin.wall_thickness = 0.008;
  const double bin_yaw = 0.3;
  const vpHomogeneousMatrix w_M_k(0.12, -0.38, 0.0, 0, 0, bin_yaw);
  const vpTranslationVector base(0, 0, 0);
  auto near = [&](double along_x, double along_y) {
    return (w_M_k * vpHomogeneousMatrix(along_x, along_y, 0, 0, 0, 0)).getTranslationVector();
  };
  // 2 cm outside the wall at the bin's +x: that wall runs along the bin's y.
  const double beside_x = app::unseen_grasp_yaw(near(0.088 + 0.02, 0.03), base, {bin}, {w_M_k});
  EXPECT_NEAR(std::remainder(beside_x - (bin_yaw + M_PI / 2), M_PI), 0.0, 1e-9);
  // Leaning on the wall at the bin's -y (its centre above the wall): along the bin's x.
  const double on_y = app::unseen_grasp_yaw(near(-0.02, -0.085), base, {bin}, {w_M_k});
  EXPECT_NEAR(std::remainder(on_y - bin_yaw, M_PI), 0.0, 1e-9);
  // 8 cm from every wall, and beyond a wall's end: the line from the base.
  const vpTranslationVector free_point = near(0.088 + 0.08, 0.0);
  EXPECT_NEAR(app::unseen_grasp_yaw(free_point, base, {bin}, {w_M_k}), std::atan2(free_point[1], free_point[0]), 1e-9);
  const vpTranslationVector past_end = near(0.088 + 0.02, 0.088 + 0.03);
  EXPECT_NEAR(app::unseen_grasp_yaw(past_end, base, {bin}, {w_M_k}), std::atan2(past_end[1], past_end[0]), 1e-9);
}

}  // namespace
