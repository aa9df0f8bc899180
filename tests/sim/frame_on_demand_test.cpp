// Frames rendered region by region against whole frames of the same scene: the same pixels
// and noise wherever a region was rendered, nothing elsewhere, and the noise stream in step.

#include "vbc/sim/frame_on_demand.hpp"

#include <cmath>
#include <memory>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "../support/look_at.hpp"
#include "vbc/sim/renderer.hpp"

namespace vbc::sim {
namespace {

std::unique_ptr<Renderer> make_renderer(const RenderConfig& c) {
  try {
    return std::make_unique<Renderer>(c);
  } catch (const std::runtime_error&) {
    return nullptr;
  }
}

#define REQUIRE_RENDERER(r) \
  if (!(r)) GTEST_SKIP() << "no EGL/OpenGL 3.3 offscreen context"

// A textured table, boxes, a cylinder, a sphere and a translucent plate.
std::shared_ptr<const std::vector<Visual>> scene() {
  auto v = std::make_shared<std::vector<Visual>>();
  Visual table;
  table.kind = Visual::Kind::kQuad;
  table.a = 0.6;
  table.b = 0.5;
  table.texture = cv::Mat(64, 64, CV_8UC3);
  cv::randu(table.texture, 60, 220);
  table.texture_key = "frame-on-demand-table";
  v->push_back(table);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  for (int k = 0; k < 6; ++k) {
    Visual b;
    b.kind = k % 3 == 0 ? Visual::Kind::kBox : k % 3 == 1 ? Visual::Kind::kCylinder : Visual::Kind::kSphere;
    b.a = b.b = b.c = 0.03;
    b.color = {0.2 + 0.1 * k, 0.8 - 0.1 * k, 0.5};
    b.w_M_v = vpHomogeneousMatrix(u(rng), u(rng), 0.03, 0.3 * k, 0.1, 0.2 * k);
    v->push_back(b);
  }
  Visual glass;
  glass.kind = Visual::Kind::kBox;
  glass.a = 0.1;
  glass.b = 0.08;
  glass.c = 0.005;
  glass.opacity = 0.4;
  glass.w_M_v = vpHomogeneousMatrix(0.05, 0.0, 0.12, 0.2, 0, 0);
  v->push_back(glass);
  return v;
}

CameraView odd_view() {
  CameraView view;
  view.width = 330;  // not a whole number of tiles
  view.height = 250;
  view.cam.initPersProjWithoutDistortion(300, 300, 164.5, 124.5);
  view.w_M_c = test::look_at({0.7, 0.1, 0.6}, {0.0, 0.0, 0.0});
  return view;
}

void expect_regions_match(int samples) {
  RenderConfig rc;
  rc.noise_sigma = 2.0;
  rc.noise_seed = 21;
  rc.samples = samples;
  auto whole = make_renderer(rc);
  auto parts = make_renderer(rc);
  REQUIRE_RENDERER(whole);
  const auto visuals = scene();
  const CameraView view = odd_view();
  const cv::Mat expected = whole->render(*visuals, view);

  FrameOnDemand frame = parts->begin_frame(visuals, view);
  const cv::Mat header = frame.image();  // taken before: must see what is rendered later
  EXPECT_EQ(cv::countNonZero(header.reshape(1)), 0);
  const std::vector<cv::Rect> regions = {cv::Rect(40, 30, 50, 41), cv::Rect(70, 50, 90, 30),
                                         cv::Rect(300, 200, 100, 100), cv::Rect(-20, 100, 40, 8)};
  cv::Mat covered(expected.size(), CV_8UC1, cv::Scalar(0));
  for (const cv::Rect& r : regions) {
    frame.render(r);
    const cv::Rect clipped = r & cv::Rect(0, 0, expected.cols, expected.rows);
    // Rendered by whole tiles: at least the region itself.
    EXPECT_EQ(cv::norm(header(clipped), expected(clipped), cv::NORM_INF), 0.0) << r;
  }
  // Tile cover, computed independently: every pixel of a 16 px tile touched by a region.
  for (const cv::Rect& r : regions) {
    const cv::Rect c = r & cv::Rect(0, 0, expected.cols, expected.rows);
    const int x0 = c.x / 16 * 16, y0 = c.y / 16 * 16;
    const int x1 = std::min(expected.cols, (c.br().x + 15) / 16 * 16);
    const int y1 = std::min(expected.rows, (c.br().y + 15) / 16 * 16);
    covered(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(255);
  }
  cv::Mat diff;
  cv::absdiff(header, expected, diff);
  cv::Mat any_diff;
  cv::transform(diff, any_diff, cv::Matx13f(1, 1, 1));
  EXPECT_EQ(cv::countNonZero(any_diff.reshape(1) & covered), 0) << "a rendered tile differs";
  cv::Mat outside = header.clone();
  outside.setTo(cv::Scalar::all(0), covered);
  EXPECT_EQ(cv::countNonZero(outside.reshape(1)), 0) << "pixels outside the rendered tiles";
  EXPECT_NEAR(frame.rendered_fraction(), cv::countNonZero(covered) / double(covered.total()), 1e-12);
  EXPECT_FALSE(frame.complete());

  frame.render_all();
  EXPECT_TRUE(frame.complete());
  EXPECT_EQ(cv::norm(frame.image(), expected, cv::NORM_INF), 0.0);
  // The noise streams stay in step: the next whole frames are equal.
  EXPECT_EQ(cv::norm(whole->render(*visuals, view), parts->render(*visuals, view), cv::NORM_INF), 0.0);
}

TEST(FrameOnDemand, RegionsEqualTheWholeFrameAndNothingElseIsDrawn) { expect_regions_match(1); }

TEST(FrameOnDemand, RegionsEqualTheWholeFrameWithMultisampling) { expect_regions_match(4); }

TEST(FrameOnDemand, AnEmptyFrameDoesNothingAndBadViewsThrow) {
  FrameOnDemand none;
  none.render(cv::Rect(0, 0, 10, 10));
  EXPECT_TRUE(none.image().empty());
  EXPECT_EQ(none.rendered_fraction(), 0.0);
  auto r = make_renderer(RenderConfig{});
  REQUIRE_RENDERER(r);
  CameraView bad = odd_view();
  bad.width = 0;
  EXPECT_THROW(r->begin_frame(scene(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::sim
