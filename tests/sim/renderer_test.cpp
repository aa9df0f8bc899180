// The offscreen renderer against vpCameraParameters' projection, and the tag textures
// against libapriltag's code tables.

#include "vbc/sim/renderer.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "../support/look_at.hpp"
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpMeterPixelConversion.h>

#include "vbc/sim/tag_texture.hpp"

namespace vbc::sim {
namespace {

std::unique_ptr<Renderer> make_renderer(RenderConfig c = {}) {
  try {
    return std::make_unique<Renderer>(c);
  } catch (const std::runtime_error& e) {
    return nullptr;
  }
}

using test::look_at;

#define REQUIRE_RENDERER(r)                                       \
  if (!(r)) GTEST_SKIP() << "no EGL/OpenGL 3.3 offscreen context"

TEST(Renderer, ProjectsAPointWhereVpCameraParametersDoes) {
  RenderConfig rc;
  rc.background = {0, 0, 0};
  rc.ambient = 1;
  rc.diffuse = 0;
  auto r = make_renderer(rc);
  REQUIRE_RENDERER(r);
  CameraView view;
  view.cam.initPersProjWithoutDistortion(610.0, 590.0, 331.3, 228.7);  // off-centre, fx != fy
  view.width = 640;
  view.height = 480;
  // Tilted and rolled a little so no axis of the image lines up with the world's.
  view.w_M_c = look_at({0.6, -0.4, 0.5}, {0.2, 0.0, 0.0}) *
               vpHomogeneousMatrix(0, 0, 0, 0.02, -0.03, 0.25);
  const std::vector<std::array<double, 3>> points = {
      {0.2, 0.0, 0.0}, {0.35, 0.1, 0.05}, {0.05, -0.12, 0.02}, {0.3, -0.2, -0.03}};
  for (const auto& p : points) {
    Visual dot;
    dot.kind = Visual::Kind::kSphere;
    dot.a = 0.003;
    dot.color = {1, 1, 1};
    dot.w_M_v = vpHomogeneousMatrix(p[0], p[1], p[2], 0, 0, 0);
    cv::Mat depth;
    const cv::Mat img = r->render({dot}, view, &depth);
    ASSERT_EQ(img.type(), CV_8UC3);
    ASSERT_EQ(img.cols, 640);
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    const cv::Moments m = cv::moments(grey, false);
    ASSERT_GT(m.m00, 0) << "point not in view";
    const double u = m.m10 / m.m00, v = m.m01 / m.m00;
    const vpColVector c_p = view.w_M_c.inverse() * vpColVector({p[0], p[1], p[2], 1.0});
    double eu = 0, ev = 0;
    vpMeterPixelConversion::convertPoint(view.cam, c_p[0] / c_p[2], c_p[1] / c_p[2], eu, ev);
    EXPECT_NEAR(u, eu, 1.0);
    EXPECT_NEAR(v, ev, 1.0);
    // Depth at the dot's centre: its near surface along the optical axis.
    const float d = depth.at<float>(int(std::lround(ev)), int(std::lround(eu)));
    EXPECT_NEAR(d, c_p[2] - 0.003, 1.5e-3);
    EXPECT_EQ(depth.at<float>(0, 0), 0.0f);  // background
  }
}

TEST(Renderer, LightsFacesByTheirAngleToTheLight) {
  RenderConfig rc;
  rc.light_direction = {0, 0, -1};
  rc.ambient = 0.2;
  rc.diffuse = 0.8;
  rc.samples = 1;
  auto r = make_renderer(rc);
  REQUIRE_RENDERER(r);
  Visual box;
  box.kind = Visual::Kind::kBox;
  box.a = box.b = box.c = 0.05;
  box.color = {1, 1, 1};
  CameraView view;
  view.cam.initPersProjWithoutDistortion(500, 500, 320, 240);
  view.w_M_c = vpHomogeneousMatrix(0, 0, 0.5, M_PI, 0, 0);  // looking straight down at the top
  const cv::Mat img = r->render({box}, view);
  const cv::Vec3b top = img.at<cv::Vec3b>(240, 320);
  EXPECT_NEAR(top[0], 255, 1);  // facing the light: ambient + diffuse = 1
  RenderConfig dim = rc;
  dim.light_direction = {1, 0, 0};  // grazing the top face: ambient only
  r->set_config(dim);
  EXPECT_NEAR(r->render({box}, view).at<cv::Vec3b>(240, 320)[0], 0.2 * 255, 1.5);
}

// A texture cached under a key from an earlier episode must not be drawn in the next one:
// set_config (called at each episode's start) drops the cache, so a quad whose key is reused
// with new content shows the new content.
TEST(Renderer, ANewEpisodeDrawsItsOwnTextures) {
  RenderConfig rc;
  rc.ambient = 1;
  rc.diffuse = 0;
  auto r = make_renderer(rc);
  REQUIRE_RENDERER(r);
  CameraView view;
  view.cam.initPersProjWithoutDistortion(400, 400, 160, 120);
  view.width = 320;
  view.height = 240;
  view.w_M_c = vpHomogeneousMatrix(0, 0, 0.5, M_PI, 0, 0);  // looking down at the quad
  Visual quad;
  quad.kind = Visual::Kind::kQuad;
  quad.a = quad.b = 0.1;
  quad.color = {1, 1, 1};
  quad.texture_key = "table-texture-same-key";
  quad.texture = cv::Mat(8, 8, CV_8UC3, cv::Scalar(255, 0, 0));  // red (textures are RGB)
  const cv::Vec3b first = r->render({quad}, view).at<cv::Vec3b>(120, 160);
  EXPECT_GT(first[2], 200);
  r->set_config(rc);
  quad.texture = cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 255));  // blue, same key
  const cv::Vec3b second = r->render({quad}, view).at<cv::Vec3b>(120, 160);
  EXPECT_GT(second[0], 200);
  EXPECT_LT(second[2], 50);
}

// Cameras of different sizes alternate every tick; each size keeps its own framebuffers.
TEST(Renderer, AlternatingImageSizesDrawEachAsAlone) {
  auto r = make_renderer();
  auto alone = make_renderer();
  REQUIRE_RENDERER(r);
  Visual box;
  box.kind = Visual::Kind::kBox;
  box.a = box.b = box.c = 0.05;
  box.color = {0.9, 0.3, 0.2};
  box.w_M_v = vpHomogeneousMatrix(0, 0, 0, 0.3, 0.2, 0.1);
  CameraView big, small;
  big.cam.initPersProjWithoutDistortion(500, 500, 319.5, 239.5);
  big.w_M_c = look_at({0.5, 0.2, 0.4}, {0, 0, 0});
  small.width = 320;
  small.height = 240;
  small.cam.initPersProjWithoutDistortion(250, 250, 159.5, 119.5);
  small.w_M_c = look_at({-0.3, 0.3, 0.5}, {0, 0, 0});
  const cv::Mat big_alone = alone->render({box}, big);
  const cv::Mat small_alone = alone->render({box}, small);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(cv::norm(r->render({box}, big), big_alone, cv::NORM_INF), 0.0) << k;
    EXPECT_EQ(cv::norm(r->render({box}, small), small_alone, cv::NORM_INF), 0.0) << k;
  }
  EXPECT_GT(cv::norm(big_alone, cv::NORM_L1), 0.0);
}

TEST(Renderer, NoiseIsSeededAndBadInputThrows) {
  RenderConfig rc;
  rc.noise_sigma = 5;
  rc.noise_seed = 7;
  auto r = make_renderer(rc);
  REQUIRE_RENDERER(r);
  CameraView view;
  view.cam.initPersProjWithoutDistortion(500, 500, 160, 120);
  view.width = 320;
  view.height = 240;
  const cv::Mat a = r->render({}, view);
  r->set_config(rc);
  const cv::Mat b = r->render({}, view);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  EXPECT_NEAR(sd[0], 5, 0.5);
  view.width = 0;
  EXPECT_THROW(r->render({}, view), std::invalid_argument);
  RenderConfig bad;
  bad.ambient = -1;
  EXPECT_THROW(r->set_config(bad), std::invalid_argument);
}

TEST(TagTexture, IsLibapriltagsCodeWithItsWhiteBorder) {
  TagConfig tag{"tag36h11", 5, 0.03};
  const cv::Mat img = tag_image(tag, 4);
  ASSERT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.cols, 10 * 4);  // 36h11: 6x6 data + black ring + white ring
  EXPECT_DOUBLE_EQ(tag_image_scale("tag36h11"), 10.0 / 8.0);
  for (int i = 0; i < img.cols; ++i) {
    EXPECT_EQ(img.at<cv::Vec3b>(0, i)[0], 255);  // white outer ring
    // Row 5 crosses the black ring (cells 1 and 8) between the white ring's cells 0 and 9.
    EXPECT_EQ(img.at<cv::Vec3b>(5, i)[0], (i < 4 || i >= 36) ? 255 : 0) << i;
  }
  EXPECT_THROW(tag_image({"tag36h11", 587, 0.03}), std::invalid_argument);
  EXPECT_THROW(tag_image({"tag99", 1, 0.03}), std::invalid_argument);
  EXPECT_EQ(tag_family_size("tag36h11"), 587);
}

}  // namespace
}  // namespace vbc::sim
