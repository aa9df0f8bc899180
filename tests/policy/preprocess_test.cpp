#include "vbc/policy/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace vbc::policy {
namespace {

TEST(CropRegion, SquareCentredOnTheRoiWithTheMargin) {
  // 40 x 20 ROI centred at (70, 40); margin 0.25 -> side 40 * 1.5 = 60.
  EXPECT_EQ(crop_region({50, 30, 40, 20}, 0.25, {200, 100}), cv::Rect(40, 10, 60, 60));
  EXPECT_EQ(crop_region({}, 0.25, {200, 100}), cv::Rect(0, 0, 200, 100));
}

TEST(CropRegion, AStretchedCropIsTheRoiGrownByTheMarginOfEachSide) {
  // 40 x 20 at (50, 30), margin 0.25: 10 px left and right, 5 px above and below.
  EXPECT_EQ(crop_region({50, 30, 40, 20}, 0.25, {200, 100}, false), cv::Rect(40, 25, 60, 30));
  EXPECT_EQ(crop_region({50, 30, 40, 20}, 0.0, {200, 100}, false), cv::Rect(50, 30, 40, 20));
  EXPECT_TRUE(square_crop("object_window"));
  EXPECT_TRUE(square_crop("object_box"));
  EXPECT_FALSE(square_crop("table_window"));
}

TEST(CropToInput, AStretchedCropShowsTheWholeRoiAndNothingBeside) {
  // A tall ROI (20 x 60) over a red column on blue: stretched, the input is all red; the
  // square crop (60 x 60 about it) also shows the blue either side.
  cv::Mat img(100, 200, CV_8UC3, cv::Scalar(255, 0, 0));
  img(cv::Rect(90, 20, 20, 60)).setTo(cv::Scalar(0, 0, 255));
  const cv::Mat stretched = crop_to_input(img, {90, 20, 20, 60}, 0.0, 16, 3, false);
  ASSERT_EQ(stretched.size(), cv::Size(16, 16));
  EXPECT_EQ(cv::mean(stretched), cv::Scalar(0, 0, 255, 0));
  const cv::Mat square = crop_to_input(img, {90, 20, 20, 60}, 0.0, 16, 3, true);
  EXPECT_NEAR(cv::mean(square)[2], 255.0 / 3, 2.0);
  EXPECT_EQ(crop_source({90, 20, 20, 60}, 0.0, {200, 100}, false), cv::Rect(90, 20, 20, 60));
}

TEST(CropToInput, CropsTheRoiAndPadsWithTheBorder) {
  // Left half red, right half blue (BGR); an ROI on the left half gives a red crop.
  cv::Mat img(100, 200, CV_8UC3, cv::Scalar(255, 0, 0));
  img(cv::Rect(0, 0, 100, 100)).setTo(cv::Scalar(0, 0, 255));
  const cv::Mat crop = crop_to_input(img, {20, 30, 30, 30}, 0.1, 16);
  ASSERT_EQ(crop.size(), cv::Size(16, 16));
  ASSERT_EQ(crop.type(), CV_8UC3);
  EXPECT_EQ(cv::mean(crop), cv::Scalar(0, 0, 255, 0));
  // An ROI at the top-left corner: the region leaves the image, the padding replicates it.
  const cv::Mat corner = crop_to_input(img, {0, 0, 10, 10}, 0.5, 8);
  EXPECT_EQ(cv::mean(corner), cv::Scalar(0, 0, 255, 0));
  // Grey input becomes 3 channels.
  const cv::Mat grey = crop_to_input(cv::Mat(10, 10, CV_8UC1, cv::Scalar(77)), {}, 0.0, 4);
  EXPECT_EQ(grey.type(), CV_8UC3);
  EXPECT_EQ(cv::mean(grey), cv::Scalar(77, 77, 77, 0));
  EXPECT_THROW(crop_to_input(cv::Mat(), {}, 0.0, 4), std::invalid_argument);
  EXPECT_THROW(crop_to_input(cv::Mat(4, 4, CV_32FC3), {}, 0.0, 4), std::invalid_argument);
}

TEST(Normalisation, MeanAndStdPerChannelInRgbOrder) {
  // Two images: B always 0, G 0 and 255 (half each), R 51 (0.2).
  cv::Mat a(4, 4, CV_8UC3, cv::Scalar(0, 0, 51));
  cv::Mat b(4, 4, CV_8UC3, cv::Scalar(0, 255, 51));
  const Normalisation n = compute_normalisation({a, b});
  EXPECT_NEAR(n.mean[0], 0.2, 1e-6);   // R
  EXPECT_NEAR(n.mean[1], 0.5, 1e-6);   // G
  EXPECT_NEAR(n.mean[2], 0.0, 1e-6);   // B
  EXPECT_NEAR(n.std[1], 0.5, 1e-6);
  EXPECT_NEAR(n.std[0], 1e-3, 1e-7);   // clamped
  std::vector<float> planes(3 * 16);
  to_planar(b, n, planes.data());
  EXPECT_NEAR(planes[0], (0.2 - 0.2) / 1e-3, 1e-3);      // R plane
  EXPECT_NEAR(planes[16], (1.0 - 0.5) / 0.5, 1e-6);      // G plane
  EXPECT_NEAR(planes[32], 0.0, 1e-6);                     // B plane
  EXPECT_THROW(compute_normalisation({}), std::invalid_argument);
}

TEST(Augment, DeterministicPerSeedAndIdentityWhenDisabled) {
  cv::Mat img(32, 32, CV_8UC3, cv::Scalar(30, 60, 90));
  cv::circle(img, {16, 16}, 8, cv::Scalar(200, 100, 50), cv::FILLED);
  AugmentConfig cfg;
  const cv::Mat a = augment(img, cfg, 11);
  const cv::Mat b = augment(img, cfg, 11);
  const cv::Mat c = augment(img, cfg, 12);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  cfg.enabled = false;
  EXPECT_EQ(cv::norm(augment(img, cfg, 11), img, cv::NORM_INF), 0.0);
  // Shift only: a pure integer translation of the disc.
  cfg = AugmentConfig{};
  cfg.rotation_deg = cfg.brightness = cfg.contrast = cfg.saturation = 0.0;
  const cv::Mat s = augment(img, cfg, 3);
  cv::Mat g0, g1;
  cv::cvtColor(img, g0, cv::COLOR_BGR2GRAY);
  cv::cvtColor(s, g1, cv::COLOR_BGR2GRAY);
  const cv::Moments a0 = cv::moments(g0 > 80, true), a1 = cv::moments(g1 > 80, true);
  EXPECT_NEAR(a0.m00, a1.m00, 1.0);  // same area: shifting keeps the disc whole
  const double dx = a1.m10 / a1.m00 - a0.m10 / a0.m00;
  EXPECT_LE(std::abs(dx), cfg.effective_shift(32) + 1e-9);
  EXPECT_NEAR(dx, std::round(dx), 1e-9);
}

TEST(Augment, DefaultShiftIsFourAtMostASixteenthOfTheSide) {
  AugmentConfig cfg;
  EXPECT_EQ(cfg.effective_shift(96), 4);
  EXPECT_EQ(cfg.effective_shift(64), 4);
  EXPECT_EQ(cfg.effective_shift(32), 2);
  EXPECT_EQ(cfg.effective_shift(8), 1);
  cfg.shift_px = 3;  // asked for: kept
  EXPECT_EQ(cfg.effective_shift(32), 3);
}

TEST(Augment, GreyImagesStayGreyAndFlipsMirror) {
  // A grey ramp, brighter to the right.
  cv::Mat ramp(16, 16, CV_8UC1);
  for (int x = 0; x < 16; ++x) ramp.col(x).setTo(static_cast<double>(x * 16));
  AugmentConfig cfg;
  cfg.shift_px = 0;
  cfg.rotation_deg = cfg.brightness = cfg.contrast = 0.0;
  cfg.hue_deg = 90.0;  // no meaning for grey: ignored
  cfg.flip_probability = 1.0;
  const cv::Mat f = augment(ramp, cfg, 5);
  ASSERT_EQ(f.type(), CV_8UC1);
  cv::Mat mirrored;
  cv::flip(ramp, mirrored, 1);
  EXPECT_EQ(cv::norm(f, mirrored, cv::NORM_INF), 0.0);
  cfg.flip_probability = 0.0;
  EXPECT_EQ(cv::norm(augment(ramp, cfg, 5), ramp, cv::NORM_INF), 0.0);
  // Brightness and contrast jitter apply to grey as to colour, within their bounds.
  cfg.brightness = 0.2;
  const cv::Mat b = augment(ramp, cfg, 9);
  ASSERT_EQ(b.type(), CV_8UC1);
  EXPECT_LE(std::abs(cv::mean(b)[0] - cv::mean(ramp)[0]), 0.2 * 255 + 1);
}

TEST(Preprocess, GreyCropsAndPlanes) {
  cv::Mat bgr(4, 4, CV_8UC3, cv::Scalar(255, 0, 0));  // pure blue
  const cv::Mat g = crop_to_input(bgr, {}, 0.0, 4, 1);
  ASSERT_EQ(g.type(), CV_8UC1);
  EXPECT_NEAR(g.at<unsigned char>(0, 0), 0.114 * 255, 1.0);  // BGR2GRAY's blue weight
  Normalisation n;
  n.mean = {0.5F, 0.5F, 0.5F};
  n.std = {0.25F, 0.25F, 0.25F};
  std::vector<float> plane(16);
  to_planar(g, n, plane.data());
  EXPECT_NEAR(plane[0], (29.0F / 255.0F - 0.5F) / 0.25F, 0.02F);
  const Normalisation stats = compute_normalisation({g});
  EXPECT_FLOAT_EQ(stats.mean[0], stats.mean[2]);
  EXPECT_NEAR(stats.mean[0], 29.0 / 255.0, 0.01);
  EXPECT_THROW(crop_to_input(bgr, {}, 0.0, 4, 2), std::invalid_argument);
}

// Analytic: a third of a turn takes pure red to pure green and green to blue; grey has no hue.
TEST(Augment, HueRotationTurnsPrimariesAndKeepsGrey) {
  cv::Mat img(4, 3, CV_8UC3);
  img.col(0).setTo(cv::Scalar(0, 0, 255));    // red (BGR)
  img.col(1).setTo(cv::Scalar(0, 255, 0));    // green
  img.col(2).setTo(cv::Scalar(128, 128, 128));  // grey
  const cv::Mat turned = rotate_hue(img, 120.0);
  const cv::Vec3b red_to = turned.at<cv::Vec3b>(0, 0), green_to = turned.at<cv::Vec3b>(0, 1);
  const cv::Vec3b grey_to = turned.at<cv::Vec3b>(0, 2);
  EXPECT_LE(red_to[2], 8);  EXPECT_GE(red_to[1], 247); EXPECT_LE(red_to[0], 8);    // green
  EXPECT_LE(green_to[1], 8); EXPECT_GE(green_to[0], 247); EXPECT_LE(green_to[2], 8);  // blue
  EXPECT_EQ(grey_to, cv::Vec3b(128, 128, 128));
  // A full turn is the identity, up to the 8-bit hue's rounding.
  EXPECT_LE(cv::norm(rotate_hue(img, 360.0), img, cv::NORM_INF), 2.0);
}

TEST(Augment, HueJitterChangesColourOnlyWhenAsked) {
  cv::Mat img(16, 16, CV_8UC3, cv::Scalar(40, 40, 200));
  AugmentConfig cfg;
  cfg.shift_px = 0;
  cfg.rotation_deg = cfg.brightness = cfg.contrast = cfg.saturation = 0.0;
  EXPECT_EQ(cv::norm(augment(img, cfg, 5), img, cv::NORM_INF), 0.0);  // hue_deg 0: untouched
  cfg.hue_deg = 180.0;
  double moved = 0;
  for (std::uint64_t seed = 0; seed < 8; ++seed) moved = std::max(moved, cv::norm(augment(img, cfg, seed), img, cv::NORM_INF));
  EXPECT_GT(moved, 60.0);  // some draw turned the red far round the wheel
}

}  // namespace
}  // namespace vbc::policy
