// locate_unexplained_change: a camera 1 m above the table looking straight down (image x along
// world x, image y along world -y), so that pixel (u, v) sees the table point
// ((u - u0) / px, -(v - v0) / py) m, analytically. A grey patch drawn at a known pixel is found
// at its table point; one inside a footprint, beyond `farthest` or smaller than min_area_px is
// not, and one touching a footprint is found by its part outside it. fallen_object_by_change:
// the same on an object's half size, in the base frame.

#include "vbc/app/loop/scene_change.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace vbc::app {
namespace {

constexpr double kPx = 500, kU0 = 320, kV0 = 240;

struct TopView {
  vpCameraParameters cam{kPx, kPx, kU0, kV0};
  // Camera z down onto the table: camera x = world x, camera y = world -y, 1 m up.
  vpHomogeneousMatrix w_M_c = vpHomogeneousMatrix(0, 0, 1.0, M_PI, 0, 0);
  cv::Mat reference = cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 110, 100));
};

cv::Mat with_patch(const cv::Mat& image, cv::Point centre, int half) {
  cv::Mat out = image.clone();
  cv::rectangle(out, cv::Rect(centre.x - half, centre.y - half, 2 * half + 1, 2 * half + 1), cv::Scalar(200, 60, 20),
                cv::FILLED);
  return out;
}

TEST(TablePointAtPixel, IsTheRayThroughThePixelOnThePlane) {
  const TopView view;
  const auto p = table_point_at_pixel(420, 140, view.cam, view.w_M_c, 0.0);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR((*p)[0], 0.2, 1e-9);
  EXPECT_NEAR((*p)[1], 0.2, 1e-9);
  // A plane 0.5 m up: half as far from the axis.
  const auto q = table_point_at_pixel(420, 140, view.cam, view.w_M_c, 0.5);
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR((*q)[0], 0.1, 1e-9);
  EXPECT_NEAR((*q)[2], 0.5, 1e-12);
  // A plane above the camera is behind it.
  EXPECT_FALSE(table_point_at_pixel(420, 140, view.cam, view.w_M_c, 2.0).has_value());
}

TEST(LocateUnexplainedChange, FindsTheLargestChangeOutsideTheFootprints) {
  const TopView view;
  cv::Mat now = with_patch(view.reference, {420, 140}, 12);  // at (0.2, 0.2)
  now = with_patch(now, {220, 340}, 20);                      // larger, at (-0.2, -0.2)
  const auto both = locate_unexplained_change(view.reference, now, view.cam, view.w_M_c, 0.0, {}, 10.0);
  ASSERT_TRUE(both.has_value());
  EXPECT_NEAR((*both)[0], -0.2, 0.002);
  EXPECT_NEAR((*both)[1], -0.2, 0.002);
  // The larger one explained (a bin there, 0.1 m square): the other.
  const std::vector<Footprint> bin = {{vpHomogeneousMatrix(-0.2, -0.2, 0.02, 0, 0, 0), {0.05, 0.05, 0.02}}};
  const auto other = locate_unexplained_change(view.reference, now, view.cam, view.w_M_c, 0.0, bin, 10.0);
  ASSERT_TRUE(other.has_value());
  EXPECT_NEAR((*other)[0], 0.2, 0.002);
  EXPECT_NEAR((*other)[1], 0.2, 0.002);
  // Both beyond `farthest` (0.28 m from the camera's foot): none.
  EXPECT_FALSE(locate_unexplained_change(view.reference, now, view.cam, view.w_M_c, 0.0, {}, 0.25).has_value());
}

// An object placed at a footprint (its start, say) and a fallen one touching it: one region of
// change, whose centroid lies between them; the footprint's image cleared first, the fallen one
// alone, pixels 436 to 456 across (x 0.232 to 0.272 m), centred at x 0.252 m.
TEST(LocateUnexplainedChange, AChangeTouchingAFootprintIsFoundByItsPartOutside) {
  const TopView view;
  cv::Mat now = with_patch(view.reference, {420, 140}, 12);  // u 408 to 432: at the footprint
  now = with_patch(now, {444, 140}, 12);                      // u 432 to 456: touches it
  const std::vector<Footprint> start = {{vpHomogeneousMatrix(0.2, 0.2, 0.0, 0, 0, 0), {0.03, 0.03, 0.0}}};
  const auto merged = locate_unexplained_change(view.reference, now, view.cam, view.w_M_c, 0.0, {}, 10.0);
  ASSERT_TRUE(merged.has_value());
  EXPECT_NEAR((*merged)[0], 0.224, 0.002);  // u 408 to 456: between the two
  const auto fallen = locate_unexplained_change(view.reference, now, view.cam, view.w_M_c, 0.0, start, 10.0);
  ASSERT_TRUE(fallen.has_value());
  EXPECT_NEAR((*fallen)[0], 0.252, 0.002);
  EXPECT_NEAR((*fallen)[1], 0.2, 0.002);
}

// A 10 cm box: its change is looked for on the plane 5 cm up (its smallest half size), so the
// patch at pixel (420, 140) is at world (0.19, 0.19); the base at world (0, 0.5) puts it at
// (0.19, -0.31) in the base frame, on the table. A base nearer the camera than the change (at
// (0, 0.25): 0.2 m from the camera's foot, the change 0.27 m) rules it out, as it does the arm.
TEST(FallenObjectByChange, IsTheChangeAtTheObjectsHalfSizeInTheBaseFrame) {
  const TopView view;
  const cv::Mat now = with_patch(view.reference, {420, 140}, 12);
  sim::ObjectConfig box;
  box.size = {0.1, 0.1, 0.1};
  const auto b_p = fallen_object_by_change(view.reference, now, view.cam, view.w_M_c,
                                           vpHomogeneousMatrix(0, 0.5, 0, 0, 0, 0), box, {});
  ASSERT_TRUE(b_p.has_value());
  EXPECT_NEAR((*b_p)[0], 0.19, 0.002);
  EXPECT_NEAR((*b_p)[1], -0.31, 0.002);
  EXPECT_NEAR((*b_p)[2], 0.0, 1e-9);
  EXPECT_FALSE(fallen_object_by_change(view.reference, now, view.cam, view.w_M_c,
                                       vpHomogeneousMatrix(0, 0.25, 0, 0, 0, 0), box, {})
                   .has_value());
}

TEST(LocateUnexplainedChange, IgnoresNoiseSmallChangesAndUnequalImages) {
  const TopView view;
  cv::Mat noisy = view.reference.clone();
  cv::Mat noise(noisy.size(), CV_8UC3);
  cv::theRNG().state = 7;  // fixed seed
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(5));  // pixel noise of 5 grey levels
  cv::add(noisy, noise, noisy);
  EXPECT_FALSE(locate_unexplained_change(view.reference, noisy, view.cam, view.w_M_c, 0.0, {}, 10.0).has_value());
  const cv::Mat speck = with_patch(view.reference, {420, 140}, 3);  // 49 px, under 60
  EXPECT_FALSE(locate_unexplained_change(view.reference, speck, view.cam, view.w_M_c, 0.0, {}, 10.0).has_value());
  const cv::Mat half(240, 320, CV_8UC3, cv::Scalar::all(0));
  EXPECT_FALSE(locate_unexplained_change(view.reference, half, view.cam, view.w_M_c, 0.0, {}, 10.0).has_value());
}

}  // namespace
}  // namespace vbc::app
