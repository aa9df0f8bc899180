// The class-agnostic object window (app/loop/object_roi.hpp) against analytic projections.
#include <gtest/gtest.h>

#include <cmath>

#include "vbc/app/loop/object_roi.hpp"

namespace {

using namespace vbc;

vpCameraParameters camera() {
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(500, 500, 320, 240);
  return cam;
}

// A camera 1 m above the world origin looking straight down (its x along world x, y along -y).
vpHomogeneousMatrix c_M_w_above() { return vpHomogeneousMatrix(0, 0, 1.0, M_PI, 0, 0); }

TEST(ObjectWindow, ProjectsTheMetricBoxAroundTheTag) {
  const app::ObjectWindow w{0.1, 0.05, 0.2};
  const vpHomogeneousMatrix c_M_w = c_M_w_above();
  const cv::Rect r = app::project_object_window(c_M_w, vpTranslationVector(0, 0, 0), camera(), {640, 480}, w);
  // The top of the box (z = 0.2) is 0.8 m from the camera: +-0.1 m -> +-62.5 px about the centre.
  EXPECT_NEAR(r.width, 125, 2);
  EXPECT_NEAR(r.height, 125, 2);
  EXPECT_NEAR(r.x + r.width / 2.0, 320, 1.5);
  EXPECT_NEAR(r.y + r.height / 2.0, 240, 1.5);
  // Moving the tag moves the window by its projection, at the same size.
  const cv::Rect moved = app::project_object_window(c_M_w, vpTranslationVector(0.08, 0, 0), camera(), {640, 480}, w);
  EXPECT_NEAR(moved.x - r.x, 0.08 * 500 / 0.8, 1.5);
  EXPECT_EQ(moved.width, r.width);
}

TEST(ObjectWindow, TheTagsOwnAxesStandInForAnUnknownWorld) {
  // A tag lying flat on the table with its face up: its axes are the world's turned about z,
  // so with a square window the box is the same when the yaw is a quarter turn.
  const vpHomogeneousMatrix c_M_w = c_M_w_above();
  const vpHomogeneousMatrix w_M_tag(0.05, -0.02, 0.04, 0, 0, M_PI / 2);
  const cv::Rect with_world =
      app::project_tag_window(c_M_w, c_M_w * w_M_tag, camera(), {640, 480});
  const cv::Rect without = app::project_tag_window(std::nullopt, c_M_w * w_M_tag, camera(), {640, 480});
  EXPECT_LE(std::abs(with_world.x - without.x), 1);
  EXPECT_LE(std::abs(with_world.y - without.y), 1);
  EXPECT_LE(std::abs(with_world.width - without.width), 1);
  EXPECT_LE(std::abs(with_world.height - without.height), 1);
}

TEST(ObjectWindow, BehindTheCameraOrOutsideTheImageIsEmpty) {
  const vpHomogeneousMatrix c_M_w = c_M_w_above();
  EXPECT_TRUE(app::project_object_window(c_M_w, vpTranslationVector(0, 0, 1.5), camera(), {640, 480}).empty());
  EXPECT_TRUE(app::project_object_window(c_M_w, vpTranslationVector(5, 0, 0), camera(), {640, 480}).empty());
}

}  // namespace
