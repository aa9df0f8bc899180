// level_tag_pose (app/loop/flat_tag.hpp): a tilted or flipped estimate of a tag lying flat
// comes back level, at its centre, with its yaw.
#include <gtest/gtest.h>

#include <cmath>

#include <visp3/core/vpThetaUVector.h>

#include "vbc/app/loop/flat_tag.hpp"

namespace {

using namespace vbc;

// A camera 1 m away looking down at 45 degrees onto the table.
vpHomogeneousMatrix w_M_c() {
  return vpHomogeneousMatrix(vpTranslationVector(1.0, 0.0, 0.8), vpRotationMatrix(vpThetaUVector(0, 0, -M_PI / 2))) *
         vpHomogeneousMatrix(vpTranslationVector(), vpRotationMatrix(vpThetaUVector(-3 * M_PI / 4, 0, 0)));
}

double yaw_of(const vpHomogeneousMatrix& M) { return std::atan2(M[1][0], M[0][0]); }

TEST(LevelTagPose, ATiltedEstimateComesBackLevelWithItsCentreAndYaw) {
  const vpHomogeneousMatrix w_M_true(0.3, -0.18, 0.07, 0, 0, 0.4);
  // The estimate: the true pose tilted by 25 degrees about its own x.
  perception::TagPose pose;
  pose.c_M_t = w_M_c().inverse() * w_M_true * vpHomogeneousMatrix(0, 0, 0, 0.436, 0, 0);
  const vpHomogeneousMatrix w_M_t = app::level_tag_pose(pose, w_M_c());
  EXPECT_NEAR(w_M_t[2][2], 1.0, 1e-9);
  for (unsigned i = 0; i < 3; ++i) EXPECT_NEAR(w_M_t[i][3], w_M_true[i][3], 1e-9);
  EXPECT_NEAR(yaw_of(w_M_t), 0.4, 1e-6);
}

TEST(LevelTagPose, TheSolutionNearerUpIsChosen) {
  const vpHomogeneousMatrix w_M_true(0.3, 0.1, 0.04, 0, 0, -1.0);
  perception::TagPose pose;
  // IPPE's first answer lies on its side (96 degrees off, as measured); the alternative is 5 off.
  pose.c_M_t = w_M_c().inverse() * w_M_true * vpHomogeneousMatrix(0, 0, 0, 0, 1.68, 0);
  pose.has_alternative = true;
  pose.alternative_c_M_t = w_M_c().inverse() * w_M_true * vpHomogeneousMatrix(0, 0, 0, 0.087, 0, 0);
  const vpHomogeneousMatrix w_M_t = app::level_tag_pose(pose, w_M_c());
  EXPECT_NEAR(yaw_of(w_M_t), -1.0, 1e-6);
  EXPECT_NEAR(w_M_t[2][2], 1.0, 1e-9);
}

TEST(LevelTagPose, AnXAxisPointingUpTakesTheYawFromY) {
  const vpHomogeneousMatrix w_M_true(0.3, 0.1, 0.04, 0, 0, 0.7);
  perception::TagPose pose;
  // Turned 90 degrees about its y: x points straight down, y still on the table.
  pose.c_M_t = w_M_c().inverse() * w_M_true * vpHomogeneousMatrix(0, 0, 0, 0, M_PI / 2, 0);
  EXPECT_NEAR(yaw_of(app::level_tag_pose(pose, w_M_c())), 0.7, 1e-6);
}

}  // namespace
