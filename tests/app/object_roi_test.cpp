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

// A camera 1 m in front of the world origin, 0.2 m up, looking along world +y level with the
// table (its x along world x, its y along world -z): a window's height shows as image rows.
vpHomogeneousMatrix c_M_w_side() {
  const vpHomogeneousMatrix w_M_c(0, -1.0, 0.2, -M_PI / 2, 0, 0);
  return w_M_c.inverse();
}

TEST(ObjectWindow, ATableWindowFollowsTheTagAcrossTheTableButNotUp) {
  const app::ObjectWindow w = app::table_window();
  ASSERT_TRUE(w.from_table);
  const vpHomogeneousMatrix c_M_w = c_M_w_side();
  const cv::Rect rest = app::project_object_window(c_M_w, vpTranslationVector(0, 0, 0.05), camera(), {640, 480}, w);
  // Lifted 10 cm: the same box (it stands on the table); the tag-centred window rises with it.
  const cv::Rect lifted = app::project_object_window(c_M_w, vpTranslationVector(0, 0, 0.15), camera(), {640, 480}, w);
  EXPECT_EQ(lifted, rest);
  const cv::Rect tag_rest = app::project_object_window(c_M_w, vpTranslationVector(0, 0, 0.05), camera(), {640, 480});
  const cv::Rect tag_lifted = app::project_object_window(c_M_w, vpTranslationVector(0, 0, 0.15), camera(), {640, 480});
  EXPECT_LT(tag_lifted.y, tag_rest.y - 20);
  // Its bottom row is 2 cm under the table top, its top 34 cm over it, at the front face (0.925
  // m from the camera, 0.075 m nearer than the tag): rows 240 - 500 (z - 0.2) / 0.925.
  EXPECT_NEAR(rest.y, 240 - 500 * (0.34 - 0.2) / 0.925, 1.5);
  EXPECT_NEAR(rest.y + rest.height, 240 + 500 * (0.2 + 0.02) / 0.925, 1.5);
  // Moved 10 cm along x, it follows: its left edge, x = 0.025 m, is leftmost at the back face
  // (1.075 m); at rest the edge x = -0.075 m was, at the front face.
  const cv::Rect moved = app::project_object_window(c_M_w, vpTranslationVector(0.1, 0, 0.05), camera(), {640, 480}, w);
  EXPECT_NEAR(rest.x, 320 - 500 * 0.075 / 0.925, 1.5);
  EXPECT_NEAR(moved.x, 320 + 500 * 0.025 / 1.075, 1.5);
  EXPECT_EQ(moved.height, rest.height);
}

TEST(ObjectWindow, EachRoiKindHasItsWindow) {
  ASSERT_TRUE(app::window_of_roi("object_window"));
  EXPECT_FALSE(app::window_of_roi("object_window")->from_table);
  EXPECT_DOUBLE_EQ(app::window_of_roi("object_window")->above, app::ObjectWindow{}.above);
  ASSERT_TRUE(app::window_of_roi("table_window"));
  EXPECT_TRUE(app::window_of_roi("table_window")->from_table);
  EXPECT_FALSE(app::window_of_roi("object_box"));
  EXPECT_FALSE(app::window_of_roi("anything"));
}

TEST(ObjectWindow, BehindTheCameraOrOutsideTheImageIsEmpty) {
  const vpHomogeneousMatrix c_M_w = c_M_w_above();
  EXPECT_TRUE(app::project_object_window(c_M_w, vpTranslationVector(0, 0, 1.5), camera(), {640, 480}).empty());
  EXPECT_TRUE(app::project_object_window(c_M_w, vpTranslationVector(5, 0, 0), camera(), {640, 480}).empty());
}

}  // namespace
