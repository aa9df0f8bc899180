#include "vbc/perception/tag_pose.hpp"

#include "tag_projection.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/core/vpMeterPixelConversion.h>

namespace vbc::perception {
namespace {

using ::testing::HasSubstr;

using internal::project_corners;

double translation_error(const vpHomogeneousMatrix& a, const vpHomogeneousMatrix& b) {
  return (a.getTranslationVector() - b.getTranslationVector()).frobeniusNorm();
}

// A tag facing the camera (ViSP's tag z points out of the face, towards the camera).
vpHomogeneousMatrix facing(double x, double y, double z, double tilt_x, double tilt_y,
                           double roll) {
  return vpHomogeneousMatrix(x, y, z, M_PI, 0, 0) * vpHomogeneousMatrix(0, 0, 0, tilt_x, tilt_y, roll);
}

TEST(TagCornerPoints, FollowTheDetectionOrderInViSPsTagFrame) {
  const auto p = tag_corner_points(0.1);
  EXPECT_DOUBLE_EQ(p[0].get_oX(), -0.05);
  EXPECT_DOUBLE_EQ(p[0].get_oY(), -0.05);
  EXPECT_DOUBLE_EQ(p[1].get_oX(), 0.05);
  EXPECT_DOUBLE_EQ(p[1].get_oY(), -0.05);
  EXPECT_DOUBLE_EQ(p[2].get_oX(), 0.05);
  EXPECT_DOUBLE_EQ(p[2].get_oY(), 0.05);
  EXPECT_DOUBLE_EQ(p[3].get_oX(), -0.05);
  EXPECT_DOUBLE_EQ(p[3].get_oY(), 0.05);
  for (const auto& q : p) EXPECT_DOUBLE_EQ(q.get_oZ(), 0.0);
}

TEST(EstimateTagPose, RecoversExactPosesFromExactCorners) {
  const vpCameraParameters cam(600, 610, 320, 240);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const vpHomogeneousMatrix truth = facing(0.1 * unit(rng), 0.08 * unit(rng),
                                             0.4 + 0.3 * (unit(rng) + 1), 0.7 * unit(rng),
                                             0.7 * unit(rng), M_PI * unit(rng));
    const auto pose = estimate_tag_pose(project_corners(truth, 0.06, cam), cam, 0.06);
    EXPECT_LT(translation_error(pose.c_M_t, truth), 1e-6) << k;
    EXPECT_LT(rotation_distance_rad(pose.c_M_t, truth), 1e-5) << k;
    EXPECT_LT(pose.reprojection_rms_px, 1e-4) << k;
    EXPECT_FALSE(pose.chosen_by_previous);
    if (pose.has_alternative) {
      EXPECT_GT(rotation_distance_rad(pose.alternative_c_M_t, truth), 0.01) << k;
      EXPECT_GE(pose.alternative_reprojection_rms_px, pose.reprojection_rms_px) << k;
    }
  }
}

TEST(EstimateTagPose, AnExactlyFrontoParallelTag) {
  // Rotation exactly pi about x: OpenCV's Rodrigues returns a zero vector there, so IPPE's
  // solutions are wrong and vpPose's Lagrange estimate must take over.
  const vpCameraParameters cam(600, 600, 320, 240);
  for (const auto& truth : {vpHomogeneousMatrix(0, 0, 0.5, M_PI, 0, 0),
                            vpHomogeneousMatrix(0.05, -0.02, 0.7, M_PI, 0, 0)}) {
    const auto pose = estimate_tag_pose(project_corners(truth, 0.05, cam), cam, 0.05);
    EXPECT_LT(translation_error(pose.c_M_t, truth), 1e-6);
    EXPECT_LT(rotation_distance_rad(pose.c_M_t, truth), 1e-5);
  }
}

TEST(EstimateTagPose, AppliesTheCameraDistortion) {
  // ViSP's one-coefficient model: kud maps undistorted to distorted pixels, kdu back. Pick kdu
  // as the least-squares inverse of kud over the image, as a calibration would.
  const double px = 600, py = 600, u0 = 320, v0 = 240, kud = 0.1;
  double num = 0, den = 0;
  for (double u = 0; u <= 640; u += 40) {
    for (double v = 0; v <= 480; v += 40) {
      // Distorted normalized point (xd, yd) -> undistorted x solving xd = x (1 + kud r^2).
      const double xd = (u - u0) / px, yd = (v - v0) / py;
      double x = xd, y = yd;
      for (int it = 0; it < 50; ++it) {
        const double f = 1 + kud * (x * x + y * y);
        x = xd / f;
        y = yd / f;
      }
      const double rd2 = xd * xd + yd * yd;
      // x = xd (1 + kdu rd2)  =>  least squares on kdu.
      num += xd * rd2 * (x - xd) + yd * rd2 * (y - yd);
      den += std::pow(xd * rd2, 2) + std::pow(yd * rd2, 2);
    }
  }
  const double kdu = num / den;
  vpCameraParameters distorted;
  distorted.initPersProjWithDistortion(px, py, u0, v0, kud, kdu);
  const vpCameraParameters pinhole(px, py, u0, v0);

  // Off-centre tags, where distortion moves the corners by several pixels.
  for (const auto& truth : {facing(0.18, 0.12, 0.5, 0.2, -0.1, 0.3),
                            facing(-0.2, -0.1, 0.6, -0.2, 0.2, 1.2)}) {
    const auto corners = project_corners(truth, 0.06, distorted);
    const auto with = estimate_tag_pose(corners, distorted, 0.06);
    const auto without = estimate_tag_pose(corners, pinhole, 0.06);
    EXPECT_LT(translation_error(with.c_M_t, truth), 0.5e-3);
    EXPECT_GT(translation_error(without.c_M_t, truth), 2e-3);
    EXPECT_LT(with.reprojection_rms_px, 0.2);
  }
}

TEST(EstimateTagPose, ThePreviousPoseResolvesThePlanarAmbiguity) {
  // A small, nearly fronto-parallel tag far away with noisy corners: the two minima have
  // nearly equal residuals and the lower one is often the flipped pose (notes/visp.md).
  const vpCameraParameters cam(600, 600, 320, 240);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int wrong_alone = 0, ambiguous = 0;
  constexpr int kTrials = 60;
  for (int k = 0; k < kTrials; ++k) {
    const vpHomogeneousMatrix truth = facing(0.1 * unit(rng), 0.1 * unit(rng), 1.2,
                                             0.25 * unit(rng), 0.25 * unit(rng), M_PI * unit(rng));
    auto corners = project_corners(truth, 0.05, cam);
    for (auto& c : corners) c.set_uv(c.get_u() + noise(rng), c.get_v() + noise(rng));
    const auto alone = estimate_tag_pose(corners, cam, 0.05);
    const auto tracked = estimate_tag_pose(corners, cam, 0.05, &truth);
    if (!alone.has_alternative) continue;
    ++ambiguous;
    ASSERT_TRUE(tracked.has_alternative);
    const double alone_error = rotation_distance_rad(alone.c_M_t, truth);
    const double alternative_error = rotation_distance_rad(alone.alternative_c_M_t, truth);
    wrong_alone += alone_error > alternative_error;
    // With the previous pose, the minimum nearer to it wins (both are within the residual
    // margin here: the two residuals differ by far less than 2x + 0.5 px).
    EXPECT_LE(rotation_distance_rad(tracked.c_M_t, truth),
              rotation_distance_rad(tracked.alternative_c_M_t, truth)) << k;
    if (tracked.chosen_by_previous) {
      EXPECT_LT(rotation_distance_rad(tracked.c_M_t, alone.alternative_c_M_t), 1e-9) << k;
      EXPECT_LT(rotation_distance_rad(tracked.alternative_c_M_t, alone.c_M_t), 1e-9) << k;
    }
  }
  EXPECT_GT(ambiguous, kTrials / 2);
  EXPECT_GT(wrong_alone, 0) << "the scenario should be ambiguous";
  RecordProperty("single_frame_wrong_choices", std::to_string(wrong_alone) + "/" +
                                                   std::to_string(ambiguous));
}

TEST(EstimateTagPose, APreviousPoseDoesNotOverrideAClearlyBetterFit) {
  // A large, strongly tilted tag: the alternative's residual is far worse, so even a previous
  // pose equal to the alternative does not select it.
  const vpCameraParameters cam(600, 600, 320, 240);
  const vpHomogeneousMatrix truth = facing(0.0, 0.0, 0.4, 0.8, 0.3, 0.4);
  const auto corners = project_corners(truth, 0.1, cam);
  const auto alone = estimate_tag_pose(corners, cam, 0.1);
  ASSERT_TRUE(alone.has_alternative);
  ASSERT_GT(alone.alternative_reprojection_rms_px, 0.5);
  const auto tracked = estimate_tag_pose(corners, cam, 0.1, &alone.alternative_c_M_t);
  EXPECT_FALSE(tracked.chosen_by_previous);
  EXPECT_LT(rotation_distance_rad(tracked.c_M_t, truth), 1e-5);
}

TEST(EstimateTagPose, RejectsNonPositiveTagSizes) {
  const vpCameraParameters cam(600, 600, 320, 240);
  const auto corners = project_corners(facing(0, 0, 0.5, 0, 0, 0), 0.05, cam);
  for (const double size : {0.0, -0.05, std::nan(""), static_cast<double>(INFINITY)}) {
    try {
      estimate_tag_pose(corners, cam, size);
      ADD_FAILURE() << "expected an exception for " << size;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("tag_size_m"));
    }
  }
}

TEST(EstimateTagPose, RejectsImpossibleIntrinsics) {
  const vpCameraParameters good(600, 600, 320, 240);
  const auto corners = project_corners(facing(0, 0, 0.5, 0, 0, 0), 0.05, good);
  // (vpCameraParameters itself refuses px = 0 or py = 0.)
  const vpCameraParameters bad(-600, 600, 320, 240);
  try {
    estimate_tag_pose(corners, bad, 0.05);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("px = -600"));
  }
  EXPECT_THROW(estimate_tag_pose(corners, vpCameraParameters(600, -1, 320, 240), 0.05),
               std::invalid_argument);
  EXPECT_THROW(estimate_tag_pose(corners, vpCameraParameters(600, 600, std::nan(""), 240), 0.05),
               std::invalid_argument);
}

TEST(EstimateTagPose, DegenerateCornersThrowRuntimeError) {
  const vpCameraParameters cam(600, 600, 320, 240);
  std::array<vpImagePoint, 4> same;
  for (auto& c : same) c.set_uv(100, 100);
  EXPECT_THROW(estimate_tag_pose(same, cam, 0.05), std::runtime_error);
  std::array<vpImagePoint, 4> line;
  for (std::size_t k = 0; k < 4; ++k) line[k].set_uv(100 + 10.0 * k, 100);
  EXPECT_THROW(estimate_tag_pose(line, cam, 0.05), std::runtime_error);
  // A self-intersecting "bow tie" (two corners swapped).
  auto bow_tie = project_corners(facing(0, 0, 0.5, 0, 0, 0), 0.05, cam);
  std::swap(bow_tie[1], bow_tie[2]);
  EXPECT_THROW(estimate_tag_pose(bow_tie, cam, 0.05), std::runtime_error);
}

TEST(ReprojectionRms, IsTheRmsPixelDistance) {
  const vpCameraParameters cam(600, 600, 320, 240);
  const vpHomogeneousMatrix c_M_t = facing(0, 0, 0.5, 0, 0, 0);
  const auto model = tag_corner_points(0.05);
  const std::vector<vpPoint> points(model.begin(), model.end());
  auto exact = project_corners(c_M_t, 0.05, cam);
  std::vector<vpImagePoint> pixels(exact.begin(), exact.end());
  EXPECT_NEAR(reprojection_rms_px(points, pixels, c_M_t, cam), 0.0, 1e-9);
  pixels[0].set_u(pixels[0].get_u() + 2.0);  // one corner 2 px off: rms = sqrt(4 / 4) = 1
  EXPECT_NEAR(reprojection_rms_px(points, pixels, c_M_t, cam), 1.0, 1e-9);
  pixels.pop_back();
  EXPECT_THROW(reprojection_rms_px(points, pixels, c_M_t, cam), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::perception
