#include "vbc/perception/hand_eye_calibration.hpp"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpThetaUVector.h>

#include "vbc/perception/tag_pose.hpp"

namespace vbc::perception {
namespace {

// A pose perturbed by Gaussian noise: sigma_t metres per axis, sigma_r radians per axis.
vpHomogeneousMatrix perturb(const vpHomogeneousMatrix& m, double sigma_t, double sigma_r, std::mt19937& rng) {
  std::normal_distribution<double> nt(0, sigma_t), nr(0, sigma_r);
  return vpHomogeneousMatrix(nt(rng), nt(rng), nt(rng), 0, 0, 0) * m *
         vpHomogeneousMatrix(0, 0, 0, nr(rng), nr(rng), nr(rng));
}

struct Truth {
  vpHomogeneousMatrix X;      // e_M_c or b_M_s
  vpHomogeneousMatrix fixed;  // b_M_t or e_M_t
};

// Stations looking at the board from varied wrist orientations, with 1 mm / 0.1 deg noise on
// both the flange and the board poses.
std::vector<HandEyeStation> stations(HandEyeSetup setup, const Truth& truth, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-0.5, 0.5), offset(-0.1, 0.1);
  std::vector<HandEyeStation> out;
  for (int i = 0; i < n; ++i) {
    const vpHomogeneousMatrix b_M_e =
        vpHomogeneousMatrix(0.4 + offset(rng), offset(rng), 0.4 + offset(rng), 0, 0, 0) *
        vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
        vpHomogeneousMatrix(0, 0, 0, angle(rng), angle(rng), 2 * angle(rng));
    // Eye-in-hand: c_M_t = (b_M_e e_M_c)^-1 b_M_t. Eye-to-hand: s_M_t = b_M_s^-1 b_M_e e_M_t.
    const vpHomogeneousMatrix c_M_t = setup == HandEyeSetup::kEyeInHand
                                          ? (b_M_e * truth.X).inverse() * truth.fixed
                                          : truth.X.inverse() * b_M_e * truth.fixed;
    out.push_back({perturb(b_M_e, 0.001, vpMath::rad(0.1), rng), perturb(c_M_t, 0.001, vpMath::rad(0.1), rng)});
  }
  return out;
}

TEST(HandEyeCalibration, EyeInHandRecoversCameraOnFlange) {
  const Truth truth{vpHomogeneousMatrix(0.03, -0.05, 0.08, 0.1, -0.05, 1.5),
                    vpHomogeneousMatrix(0.5, 0.05, 0.0, 0, 0, 0.3)};
  const auto r = calibrate_hand_eye(stations(HandEyeSetup::kEyeInHand, truth, 12, 1), HandEyeSetup::kEyeInHand);
  EXPECT_LT((r.solution.getTranslationVector() - truth.X.getTranslationVector()).frobeniusNorm(), 0.002);
  EXPECT_LT(rotation_distance_rad(r.solution, truth.X), vpMath::rad(0.5));
  EXPECT_LT((r.board_pose.getTranslationVector() - truth.fixed.getTranslationVector()).frobeniusNorm(), 0.005);
  ASSERT_EQ(r.translation_residual_m.size(), 12u);
  // With 1 mm noise on both inputs the loop closes to a few millimetres.
  EXPECT_LT(r.translation_rms_m, 0.01);
  EXPECT_GT(r.translation_rms_m, 0.0);
}

TEST(HandEyeCalibration, EyeToHandRecoversFixedCameraInBase) {
  const Truth truth{vpHomogeneousMatrix(0.9, 0.1, 0.7, 2.4, 0.3, -0.2),
                    vpHomogeneousMatrix(0.0, 0.02, 0.05, 0, 0, 0.4)};
  const auto r = calibrate_hand_eye(stations(HandEyeSetup::kEyeToHand, truth, 12, 2), HandEyeSetup::kEyeToHand);
  EXPECT_LT((r.solution.getTranslationVector() - truth.X.getTranslationVector()).frobeniusNorm(), 0.002);
  EXPECT_LT(rotation_distance_rad(r.solution, truth.X), vpMath::rad(0.5));
}

TEST(HandEyeCalibration, RefusesTooFewStations) {
  const Truth truth{vpHomogeneousMatrix(0.03, -0.05, 0.08, 0.1, -0.05, 1.5), vpHomogeneousMatrix()};
  EXPECT_THROW(calibrate_hand_eye(stations(HandEyeSetup::kEyeInHand, truth, 2, 3), HandEyeSetup::kEyeInHand),
               std::runtime_error);
}

TEST(HandEyeCalibration, RefusesRotationsAboutOneAxisOnly) {
  const vpHomogeneousMatrix e_M_c(0.03, -0.05, 0.08, 0.1, -0.05, 1.5), b_M_t(0.5, 0, 0, 0, 0, 0);
  std::vector<HandEyeStation> s;
  for (int i = 0; i < 6; ++i) {
    const vpHomogeneousMatrix b_M_e = vpHomogeneousMatrix(0.4, 0.02 * i, 0.4, 0, 0, 0.2 * i);
    s.push_back({b_M_e, (b_M_e * e_M_c).inverse() * b_M_t});
  }
  try {
    calibrate_hand_eye(s, HandEyeSetup::kEyeInHand);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("degenerate"));
  }
}

}  // namespace
}  // namespace vbc::perception
