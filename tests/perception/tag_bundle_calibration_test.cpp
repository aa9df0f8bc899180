#include "vbc/perception/tag_bundle_calibration.hpp"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/core/vpMeterPixelConversion.h>

#include "vbc/perception/tag_pose.hpp"

namespace vbc::perception {
namespace {

constexpr double kTagSize = 0.04;

// Three tags on a box: the master on the top face, two on side faces (not coplanar), and a
// fourth on the far side that is never seen with the master, only with tag 2.
std::map<int, vpHomogeneousMatrix> true_bundle() {
  return {{1, vpHomogeneousMatrix()},
          {2, vpHomogeneousMatrix(0.06, 0.0, -0.03, 0, M_PI / 2, 0)},
          {3, vpHomogeneousMatrix(0.0, 0.06, -0.03, -M_PI / 2, 0, 0)},
          {4, vpHomogeneousMatrix(0.07, 0.0, -0.12, 0, M_PI / 2, 0)}};
}

vpCameraParameters camera() {
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(600, 600, 320, 240);
  return cam;
}

// Detections from projecting the true corners, with Gaussian noise: images alternate between
// views of tags {1, 2, 3} and views of tags {2, 4}.
std::vector<std::vector<TagDetection>> observations(double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_px);
  std::uniform_real_distribution<double> a(-0.35, 0.35);
  const auto bundle = true_bundle();
  const auto corners = tag_corner_points(kTagSize);
  std::vector<std::vector<TagDetection>> images;
  for (int i = 0; i < 40; ++i) {
    const bool near_side = i % 2 == 0;
    // Look at the box from above and from the +x / +y side.
    const vpHomogeneousMatrix c_M_m = vpHomogeneousMatrix(0, 0, 0.45, 0, 0, 0) *
                                      vpHomogeneousMatrix(0, 0, 0, a(rng), a(rng), a(rng)) *
                                      vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
                                      vpHomogeneousMatrix(0, 0, 0, 0, -0.7, 0.3) *
                                      vpHomogeneousMatrix(-0.03, -0.02, 0.02, 0, 0, 0);
    std::vector<TagDetection> dets;
    const std::vector<int> visible = near_side ? std::vector<int>{1, 2, 3} : std::vector<int>{2, 4};
    for (int id : visible) {
      TagDetection d;
      d.id = id;
      const vpHomogeneousMatrix c_M_t = c_M_m * bundle.at(id);
      for (std::size_t k = 0; k < 4; ++k) {
        vpPoint p = corners[k];
        p.track(c_M_t);
        double u = 0, v = 0;
        vpMeterPixelConversion::convertPoint(camera(), p.get_x(), p.get_y(), u, v);
        d.corners[k].set_uv(u + noise(rng), v + noise(rng));
      }
      dets.push_back(d);
    }
    images.push_back(dets);
  }
  return images;
}

TEST(TagBundleCalibration, RecoversKnownRelativePoses) {
  // 0.2 px per axis: libapriltag's corner noise on ~50 px tags (about 0.25 px RMS in 2-D).
  const auto r = calibrate_tag_bundle(observations(0.2, 5), camera(), kTagSize, 1);
  ASSERT_EQ(r.m_M_t.size(), 4u);
  for (const auto& [id, truth] : true_bundle()) {
    const auto& est = r.m_M_t.at(id);
    EXPECT_LT((est.getTranslationVector() - truth.getTranslationVector()).frobeniusNorm(), 0.001) << "tag " << id;
    EXPECT_LT(rotation_distance_rad(est, truth), vpMath::rad(0.2)) << "tag " << id;
  }
  // The joint refinement lowers the reprojection error to the noise level.
  EXPECT_LE(r.rms_px, r.initial_rms_px);
  EXPECT_NEAR(r.rms_px, 0.2 * std::sqrt(2.0), 0.1);
  EXPECT_EQ(r.views_per_tag.at(4), 20);
}

TEST(TagBundleCalibration, RefusesMissingMaster) {
  EXPECT_THROW(calibrate_tag_bundle(observations(0.3, 5), camera(), kTagSize, 9), std::runtime_error);
}

TEST(TagBundleCalibration, RefusesTagNotLinkedToMaster) {
  auto images = observations(0.3, 5);
  // Tag 4 is seen only with tag 2; without tag 2 it floats free.
  for (auto& image : images) {
    image.erase(std::remove_if(image.begin(), image.end(), [](const TagDetection& d) { return d.id == 2; }),
                image.end());
  }
  try {
    calibrate_tag_bundle(images, camera(), kTagSize, 1);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("tag 4"));
  }
}

}  // namespace
}  // namespace vbc::perception
