#include "vbc/perception/extrinsic_calibration.hpp"

#include <random>

#include <gtest/gtest.h>

#include "../support/planar_render.hpp"
#include "vbc/perception/calibration_board.hpp"
#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_pose.hpp"

namespace vbc::perception {
namespace {

// A fixed scene camera looking down at a 10 cm reference tag on the table, 0.8 m away; each
// image differs by sensor noise. The world frame is the reference tag's frame.
TEST(ExtrinsicCalibration, RecoversFixedCameraFromRenderedReferenceTag) {
  BoardSpec one_tag;
  one_tag.rows = one_tag.cols = 1;
  one_tag.tag_size_m = 0.10;
  one_tag.spacing_m = 0.025;
  one_tag.first_id = 7;
  const auto print = render_board(one_tag, 150);
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(800, 800, 320, 240);
  const vpHomogeneousMatrix w_M_s_true = vpHomogeneousMatrix(0.1, -0.45, 0.65, 0, 0, 0) *
                                         vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
                                         vpHomogeneousMatrix(0, 0, 0, 0.6, 0.1, 0.2);
  const auto clean = test::render_plane(print.image, print.px_per_m, print.origin_px, w_M_s_true.inverse(), cam, 640, 480);

  TagDetector detector;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 4.0);  // grey levels
  std::vector<vpHomogeneousMatrix> s_M_w;
  for (int i = 0; i < 8; ++i) {
    vpImage<unsigned char> image = clean;
    for (unsigned k = 0; k < image.getSize(); ++k) {
      image.bitmap[k] = static_cast<unsigned char>(std::clamp(image.bitmap[k] + noise(rng), 0.0, 255.0));
    }
    const auto dets = detector.detect(image);
    ASSERT_EQ(dets.size(), 1u);
    s_M_w.push_back(estimate_tag_pose(dets[0].corners, cam, one_tag.tag_size_m).c_M_t);
  }
  // One image where the reference was bumped by 5 cm: an outlier to reject.
  s_M_w.push_back(s_M_w.front() * vpHomogeneousMatrix(0.05, 0, 0, 0, 0, 0));

  const auto r = calibrate_extrinsics(s_M_w);
  EXPECT_LT((r.w_M_s.getTranslationVector() - w_M_s_true.getTranslationVector()).frobeniusNorm(), 0.002);
  EXPECT_LT(rotation_distance_rad(r.w_M_s, w_M_s_true), vpMath::rad(0.2));
  EXPECT_EQ(r.statistics.inlier_count, 8u);
  EXPECT_FALSE(r.statistics.inlier.back());
  EXPECT_LT(r.statistics.translation_std_m, 0.002);
}

TEST(ExtrinsicCalibration, RefusesDisagreeingImages) {
  std::vector<vpHomogeneousMatrix> s_M_w;
  for (int i = 0; i < 4; ++i) s_M_w.emplace_back(0.1 * i, 0, 1, 0, 0, 0.3 * i);
  EXPECT_THROW(calibrate_extrinsics(s_M_w), std::runtime_error);
  EXPECT_THROW(calibrate_extrinsics({}), std::runtime_error);
}

}  // namespace
}  // namespace vbc::perception
