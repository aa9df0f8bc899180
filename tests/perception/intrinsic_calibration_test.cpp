#include "vbc/perception/intrinsic_calibration.hpp"

#include <filesystem>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <visp3/io/vpImageIo.h>

#include "../support/planar_render.hpp"
#include "vbc/perception/calibration_board.hpp"
#include "vbc/perception/tag_detector.hpp"

namespace vbc::perception {
namespace {

namespace fs = std::filesystem;

constexpr unsigned kWidth = 640, kHeight = 480;

vpCameraParameters true_camera() {
  vpCameraParameters cam;
  cam.initPersProjWithDistortion(600.0, 604.0, 322.5, 236.0, -0.12, 0.12);
  return cam;
}

BoardSpec tag_board() {
  BoardSpec spec;
  spec.type = BoardType::kAprilTag;
  spec.rows = 6;
  spec.cols = 8;
  // 40 mm tags: about 50 px at half a metre, where libapriltag's corners reach ~0.25 px RMS.
  spec.tag_size_m = 0.04;
  spec.spacing_m = 0.01;
  return spec;
}

// Camera poses looking at the board centre from varied directions, tilted 15 to 40 degrees.
std::vector<vpHomogeneousMatrix> view_poses(const BoardSpec& spec, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> tilt(vpMath::rad(15), vpMath::rad(40));
  std::uniform_real_distribution<double> dir(0, 2 * M_PI);
  std::uniform_real_distribution<double> dist(0.42, 0.55);
  std::uniform_real_distribution<double> roll(-0.3, 0.3);
  const double cx = (spec.cols - 1) * spec.pitch_m() / 2, cy = -(spec.rows - 1) * spec.pitch_m() / 2;
  std::vector<vpHomogeneousMatrix> poses;
  for (int i = 0; i < n; ++i) {
    const double a = dir(rng), t = tilt(rng);
    // Board frame (z out of the print) seen by a camera looking down its -z, then tilted.
    const vpHomogeneousMatrix c_M_center = vpHomogeneousMatrix(0, 0, dist(rng), 0, 0, 0) *
                                           vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
                                           vpHomogeneousMatrix(0, 0, 0, 0, 0, roll(rng));
    const vpHomogeneousMatrix tilt_M(0, 0, 0, t * std::cos(a), t * std::sin(a), 0);
    const vpHomogeneousMatrix center_M_b(-cx, -cy, 0, 0, 0, 0);
    poses.push_back(c_M_center * tilt_M * center_M_b);
  }
  return poses;
}

// Noise-free views of the tag board by the distorted true camera, rendered and detected once
// for the whole suite (the rendering dominates the tests' time).
const std::vector<BoardView>& clean_views() {
  static const std::vector<BoardView> views = [] {
    const auto spec = tag_board();
    const auto board = render_board(spec, 200);
    TagDetector detector;
    std::vector<BoardView> out;
    for (const auto& c_M_b : view_poses(spec, 12, 7)) {
      const auto image = test::render_plane(board.image, board.px_per_m, board.origin_px, c_M_b,
                                            true_camera(), kWidth, kHeight);
      if (auto view = detect_board(spec, image, &detector, 8)) out.push_back(*view);
    }
    return out;
  }();
  return views;
}

std::vector<BoardView> with_corner_noise(std::vector<BoardView> views, double sigma_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_px);
  for (auto& view : views) {
    for (auto& ip : view.image_points) ip.set_uv(ip.get_u() + noise(rng), ip.get_v() + noise(rng));
  }
  return views;
}

TEST(IntrinsicCalibration, RecoversKnownIntrinsicsFromRenderedTagBoard) {
  const auto cam = true_camera();
  const auto& views = clean_views();
  ASSERT_GE(views.size(), 10u);
  IntrinsicCalibrationConfig config;
  config.distortion = DistortionModel::kRadial;
  const auto r = calibrate_intrinsics(views, kWidth, kHeight, config);
  EXPECT_NEAR(r.cam.get_px(), cam.get_px(), 0.005 * cam.get_px());
  EXPECT_NEAR(r.cam.get_py(), cam.get_py(), 0.005 * cam.get_py());
  EXPECT_NEAR(r.cam.get_u0(), cam.get_u0(), 2.0);
  EXPECT_NEAR(r.cam.get_v0(), cam.get_v0(), 2.0);
  EXPECT_NEAR(r.cam.get_kud(), cam.get_kud(), 0.02);
  EXPECT_LT(r.reprojection_rms_px, 0.3);
  EXPECT_GT(r.px_std, 0.0);
  EXPECT_LT(r.px_std, 0.005 * cam.get_px());
}

TEST(IntrinsicCalibration, StaysWithinOnePercentWithHalfPixelCornerNoise) {
  const auto cam = true_camera();
  const auto views = with_corner_noise(clean_views(), 0.5, 11);
  ASSERT_GE(views.size(), 10u);
  IntrinsicCalibrationConfig config;
  config.distortion = DistortionModel::kRadial;
  const auto r = calibrate_intrinsics(views, kWidth, kHeight, config);
  EXPECT_NEAR(r.cam.get_px(), cam.get_px(), 0.01 * cam.get_px());
  EXPECT_NEAR(r.cam.get_py(), cam.get_py(), 0.01 * cam.get_py());
  EXPECT_NEAR(r.cam.get_u0(), cam.get_u0(), 0.01 * cam.get_u0());
  EXPECT_NEAR(r.cam.get_v0(), cam.get_v0(), 0.01 * cam.get_v0());
  // Corner noise of 0.5 px per axis: the residual RMS (both axes) is about 0.5 * sqrt(2).
  EXPECT_NEAR(r.reprojection_rms_px, 0.5 * std::sqrt(2.0), 0.15);
}

TEST(IntrinsicCalibration, AgreesWithOpenCvOnVispGridImages) {
  const fs::path dir = fs::path(VBC_VISP_IMAGES_DIR) / "calibration";
  if (!fs::exists(dir / "grid36-01.pgm")) GTEST_SKIP() << "visp-images-data not installed";
  BoardSpec spec;
  spec.type = BoardType::kCircles;
  spec.rows = 6;
  spec.cols = 6;
  spec.spacing_m = 0.03;
  std::vector<BoardView> views;
  unsigned w = 0, h = 0;
  for (int i = 1; i <= 4; ++i) {
    vpImage<unsigned char> image;
    vpImageIo::read(image, (dir / ("grid36-0" + std::to_string(i) + ".pgm")).string());
    w = image.getWidth();
    h = image.getHeight();
    auto view = detect_board(spec, image, nullptr);
    ASSERT_TRUE(view.has_value()) << "grid not found in image " << i;
    views.push_back(*view);
  }
  IntrinsicCalibrationConfig config;
  config.max_relative_focal_std = 0.05;  // four near-frontal views
  const auto r = calibrate_intrinsics(views, w, h, config);

  // OpenCV, run independently on the same points, same pinhole model.
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto& v : views) {
    obj.emplace_back();
    img.emplace_back();
    for (std::size_t k = 0; k < v.size(); ++k) {
      obj.back().emplace_back(v.points[k].get_oX(), v.points[k].get_oY(), v.points[k].get_oZ());
      img.back().emplace_back(v.image_points[k].get_u(), v.image_points[k].get_v());
    }
  }
  cv::Mat k, d;
  std::vector<cv::Mat> rv, tv;
  const double cv_rms = cv::calibrateCamera(
      obj, img, cv::Size(static_cast<int>(w), static_cast<int>(h)), k, d, rv, tv,
      cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3);
  EXPECT_NEAR(r.cam.get_px(), k.at<double>(0, 0), 0.01 * k.at<double>(0, 0));
  EXPECT_NEAR(r.cam.get_py(), k.at<double>(1, 1), 0.01 * k.at<double>(1, 1));
  EXPECT_NEAR(r.cam.get_u0(), k.at<double>(0, 2), 0.01 * k.at<double>(0, 2));
  EXPECT_NEAR(r.cam.get_v0(), k.at<double>(1, 2), 0.01 * k.at<double>(1, 2));
  EXPECT_LT(r.reprojection_rms_px, 0.5);
  EXPECT_LT(cv_rms, 0.5);
}

TEST(IntrinsicCalibration, RefusesTooFewViews) {
  const std::vector<BoardView> views(clean_views().begin(), clean_views().begin() + 2);
  try {
    calibrate_intrinsics(views, kWidth, kHeight, {});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("too few usable views"));
  }
}

TEST(IntrinsicCalibration, RefusesFrontoParallelViews) {
  const auto spec = tag_board();
  const auto board = render_board(spec, 200);
  TagDetector detector;
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(600, 600, 320, 240);
  std::vector<BoardView> views;
  const double cx = (spec.cols - 1) * spec.pitch_m() / 2, cy = -(spec.rows - 1) * spec.pitch_m() / 2;
  for (int i = 0; i < 5; ++i) {
    // Facing the camera squarely, at several distances, offsets and rolls about the axis.
    const vpHomogeneousMatrix c_M_b = vpHomogeneousMatrix(0.01 * i, -0.005 * i, 0.45 + 0.02 * i, 0, 0, 0) *
                                      vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
                                      vpHomogeneousMatrix(0, 0, 0, 0, 0, 0.1 * i) *
                                      vpHomogeneousMatrix(-cx, -cy, 0, 0, 0, 0);
    auto view = detect_board(spec, test::render_plane(board.image, board.px_per_m, board.origin_px, c_M_b, cam, kWidth, kHeight),
                             &detector, 8);
    ASSERT_TRUE(view.has_value());
    views.push_back(*view);
  }
  try {
    calibrate_intrinsics(views, kWidth, kHeight, {});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("degenerate"));
  }
}

}  // namespace
}  // namespace vbc::perception
