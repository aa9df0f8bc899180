#include "vbc/perception/pose_statistics.hpp"

#include <random>

#include <gtest/gtest.h>
#include <visp3/core/vpThetaUVector.h>

namespace vbc::perception {
namespace {

TEST(PoseStatistics, MeanOfSymmetricPerturbationsIsTheCentre) {
  const vpHomogeneousMatrix centre(0.1, 0.2, 0.3, 0.4, -0.2, 1.0);
  std::vector<vpHomogeneousMatrix> poses;
  for (double s : {-1.0, 1.0}) {
    poses.push_back(centre * vpHomogeneousMatrix(0.01 * s, 0, 0, 0.05 * s, 0, 0));
    poses.push_back(centre * vpHomogeneousMatrix(0, 0.02 * s, 0, 0, 0.05 * s, 0));
  }
  const auto mean = mean_pose(poses);
  // Rotations about perpendicular axes by +-a average to the centre to second order in a.
  EXPECT_LT(vpThetaUVector((centre.getRotationMatrix().t() * mean.getRotationMatrix())).getTheta(), 1e-3);
  EXPECT_LT((mean.getTranslationVector() - centre.getTranslationVector()).frobeniusNorm(), 1e-3);
  EXPECT_THROW(mean_pose({}), std::invalid_argument);
}

TEST(PoseStatistics, RobustMeanRejectsOutliersAndReportsSpread) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 0.001);
  const vpHomogeneousMatrix truth(0.5, 0, 1, 0, 0.3, 0);
  std::vector<vpHomogeneousMatrix> poses;
  for (int i = 0; i < 20; ++i) poses.push_back(truth * vpHomogeneousMatrix(n(rng), n(rng), n(rng), n(rng), n(rng), n(rng)));
  poses.push_back(truth * vpHomogeneousMatrix(0.2, 0, 0, 0, 0, 0));
  poses.push_back(truth * vpHomogeneousMatrix(0, 0, 0, 0.5, 0, 0));
  const auto r = robust_mean_pose(poses);
  EXPECT_EQ(r.inlier_count, 20u);
  EXPECT_FALSE(r.inlier[20]);
  EXPECT_FALSE(r.inlier[21]);
  EXPECT_LT((r.mean.getTranslationVector() - truth.getTranslationVector()).frobeniusNorm(), 0.001);
  // RMS of a 3-D Gaussian with 1 mm per axis: about sqrt(3) mm.
  EXPECT_NEAR(r.translation_std_m, std::sqrt(3.0) * 0.001, 0.0007);
}

}  // namespace
}  // namespace vbc::perception
