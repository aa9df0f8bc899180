#include "vbc/perception/tag_detector.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/io/vpImageIo.h>

#include "tag_render.hpp"
#include "vbc/perception/tag_pose.hpp"
#include "tag_projection.hpp"
#include "visp_dataset.hpp"

namespace vbc::perception {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string validate_message(const TagDetectorConfig& config) {
  try {
    config.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

using internal::project_corners;

TEST(TagDetectorConfig, DefaultsAreValid) { EXPECT_NO_THROW(TagDetectorConfig{}.validate()); }

TEST(TagDetectorConfig, EachViolationNamesFieldValueAndRule) {
  TagDetectorConfig c;
  c.quad_decimate = 0.5;
  EXPECT_EQ(validate_message(c),
            "TagDetectorConfig::quad_decimate = 0.5. Violated constraint: quad_decimate >= 1");
  c = {};
  c.threads = 0;
  EXPECT_THAT(validate_message(c), HasSubstr("TagDetectorConfig::threads = 0"));
  c = {};
  c.decode_sharpening = -1;
  EXPECT_THAT(validate_message(c), HasSubstr("decode_sharpening >= 0"));
  c = {};
  c.max_corrected_bits = 4;
  EXPECT_THAT(validate_message(c), HasSubstr("0 <= max_corrected_bits <= 3"));
  c = {};
  c.quad_sigma = std::nan("");
  EXPECT_THAT(validate_message(c), HasSubstr("quad_sigma = nan"));
  c = {};
  c.min_white_black_diff = 256;
  EXPECT_THAT(validate_message(c), HasSubstr("0 <= min_white_black_diff <= 255"));
  c = {};
  c.families.clear();
  EXPECT_THAT(validate_message(c), HasSubstr("at least one family"));
  c = {};
  c.families = {TagFamily::k36h11, TagFamily::k36h11};
  EXPECT_THAT(validate_message(c), HasSubstr("each family at most once"));
}

TEST(TagDetectorConfig, CorrectedBitsDefaultToOneForTheBigFamilies) {
  TagDetectorConfig c;
  EXPECT_EQ(c.corrected_bits(TagFamily::k36h11), 2);
  EXPECT_EQ(c.corrected_bits(TagFamily::kStandard41h12), 2);
  EXPECT_EQ(c.corrected_bits(TagFamily::kStandard52h13), 1);
  EXPECT_EQ(c.corrected_bits(TagFamily::kCircle49h12), 1);
  EXPECT_EQ(c.corrected_bits(TagFamily::k16h5), 0);
  c.max_corrected_bits = 0;
  EXPECT_EQ(c.corrected_bits(TagFamily::k36h11), 0);
}

TEST(TagDetector, RejectsAnInvalidConfig) {
  TagDetectorConfig c;
  c.threads = -2;
  EXPECT_THROW(TagDetector{c}, std::invalid_argument);
}

TEST(TagDetector, RejectsAnEmptyImage) {
  TagDetector detector;
  const vpImage<unsigned char> empty;
  EXPECT_THROW(detector.detect(empty), std::invalid_argument);
}

TEST(TagDetector, TinyAndBlankImagesGiveNoDetection) {
  TagDetector detector;
  for (unsigned size : {1u, 2u, 3u, 4u, 7u, 8u, 9u, 31u}) {
    const vpImage<unsigned char> tiny(size, size, 200);
    EXPECT_TRUE(detector.detect(tiny).empty()) << size;
  }
  const vpImage<unsigned char> blank(480, 640, 255);
  EXPECT_TRUE(detector.detect(blank).empty());
}

// --- visp-images-data: AprilTag/AprilTag.pgm, 12 tags 36h11 ids 8 to 19 -----------------------

class RegressionImage : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = internal::visp_images_dir() / "AprilTag";
    if (!fs::exists(dir_ / "AprilTag.pgm")) GTEST_SKIP() << "visp-images-data not installed";
    vpImageIo::read(image_, (dir_ / "AprilTag.pgm").string());
  }
  fs::path dir_;
  vpImage<unsigned char> image_;
  // The camera and tag size of ViSP's testAprilTag.cpp.
  const vpCameraParameters cam_{615.1674805, 615.1675415, 312.1889954, 243.4373779};
  static constexpr double kTagSize = 0.053;
};

TEST_F(RegressionImage, FindsAllTwelveTagsAtTheRecordedCorners) {
  const auto truth = internal::read_regression_corners(dir_ / "ground_truth_detection.txt");
  ASSERT_EQ(truth.size(), 12u);
  TagDetector detector;
  const auto detections = detector.detect(image_);
  ASSERT_EQ(detections.size(), 12u);
  for (std::size_t k = 0; k < detections.size(); ++k) {
    const auto& d = detections[k];
    EXPECT_EQ(d.family, TagFamily::k36h11);
    EXPECT_EQ(d.id, static_cast<int>(8 + k));  // sorted by id
    ASSERT_TRUE(truth.count(d.id));
    for (std::size_t c = 0; c < 4; ++c) {
      // ViSP 3.5 recorded these with its bundled libapriltag 3.1.1; ViSP's own test allows 0.5.
      EXPECT_LT(vpImagePoint::distance(d.corners[c], truth.at(d.id)[c]), 0.1)
          << "id " << d.id << " corner " << c;
    }
  }
}

TEST_F(RegressionImage, PosesMatchTheGroundTruthWithin2mmAnd5mrad) {
  const auto truth = internal::read_regression_poses(dir_ / "ground_truth_pose.txt");
  TagDetector detector;
  const auto detections = detector.detect(image_);
  ASSERT_EQ(detections.size(), 12u);
  for (const auto& d : detections) {
    ASSERT_TRUE(truth.count(d.id));
    const auto pose = estimate_tag_pose(d.corners, cam_, kTagSize);
    const vpPoseVector est(pose.c_M_t), gt(truth.at(d.id));
    for (unsigned i = 0; i < 3; ++i) EXPECT_NEAR(est[i], gt[i], 0.002) << "id " << d.id;
    for (unsigned i = 3; i < 6; ++i) EXPECT_NEAR(est[i], gt[i], 0.005) << "id " << d.id;
    EXPECT_LT(pose.reprojection_rms_px, 1.0) << "id " << d.id;
  }
}

// The same tags, in the same order, each corner within `max_px` of the expected one.
void expect_same_tags(const std::vector<TagDetection>& got, const std::vector<TagDetection>& expected,
                      double max_px) {
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].id, expected[k].id);
    for (std::size_t c = 0; c < 4; ++c) {
      EXPECT_LT(vpImagePoint::distance(got[k].corners[c], expected[k].corners[c]), max_px) << "tag " << k;
    }
  }
}

TEST_F(RegressionImage, DecimationAndThreadsKeepEveryTag) {
  TagDetector reference;
  TagDetectorConfig c;
  c.quad_decimate = 2.0;
  c.threads = 2;
  TagDetector fast(c);
  // Edge refinement on the full image keeps the corners close to the undecimated ones.
  expect_same_tags(fast.detect(image_), reference.detect(image_), 0.5);
}

TEST_F(RegressionImage, ARaisedContrastFloorKeepsEveryTagAtItsCorners) {
  // The printed tags of a real photograph have far more contrast than 20 grey levels.
  TagDetector reference;
  TagDetectorConfig c;
  c.min_white_black_diff = 20;
  TagDetector raised(c);
  expect_same_tags(raised.detect(image_), reference.detect(image_), 0.05);
}

TEST_F(RegressionImage, OtherFamiliesFindNothing) {
  // The image holds only 36h11 tags. 16h5 with libapriltag's 2-bit correction finds 8 false
  // tags here, hence its default of 0 corrected bits.
  for (const auto family : {TagFamily::k25h9, TagFamily::k16h5, TagFamily::kCircle21h7}) {
    TagDetectorConfig c;
    c.families = {family};
    TagDetector detector(c);
    EXPECT_TRUE(detector.detect(image_).empty()) << family_name(family);
  }
  TagDetectorConfig two_bits;
  two_bits.families = {TagFamily::k16h5};
  two_bits.max_corrected_bits = 2;
  EXPECT_FALSE(TagDetector(two_bits).detect(image_).empty());
}

// --- visp-images-data: AprilTag/benchmark/640x480, eight families, ids 0 to 4 -------------------

struct BenchmarkCase {
  TagFamily family;
  const char* file;
};

class BenchmarkRenders : public ::testing::TestWithParam<BenchmarkCase> {};

TEST_P(BenchmarkRenders, DetectsIdsZeroToFourWithinViSPsPoseLimits) {
  const auto dir = internal::visp_images_dir() / "AprilTag" / "benchmark" / "640x480";
  if (!fs::exists(dir / GetParam().file)) GTEST_SKIP() << "visp-images-data not installed";
  vpImage<unsigned char> image;
  vpImageIo::read(image, (dir / GetParam().file).string());
  TagDetectorConfig c;
  c.families = {GetParam().family};
  TagDetector detector(c);
  const auto detections = detector.detect(image);
  ASSERT_EQ(detections.size(), 5u);
  const vpCameraParameters cam(700, 700, 320, 240);
  // ViSP's testAprilTag.cpp limits, per id: translation and rotation RMS (m, rad).
  const double max_t[] = {0.025, 0.09, 0.05, 0.13, 0.09};
  const double max_r[] = {0.04, 0.075, 0.07, 0.18, 0.13};
  for (int id = 0; id < 5; ++id) {
    const auto& d = detections[static_cast<std::size_t>(id)];
    EXPECT_EQ(d.id, id);
    EXPECT_EQ(d.family, GetParam().family);
    // Printed widths 0.25 m (ids 0-2) and 0.125 m (ids 3-4), white border included.
    const double size = (id < 3 ? 0.25 : 0.125) * black_square_fraction(GetParam().family);
    const auto truth = internal::read_benchmark_pose(dir / ("cMo_" + std::to_string(id) + ".txt"));
    const auto pose = estimate_tag_pose(d.corners, cam, size);
    const vpPoseVector est(pose.c_M_t), gt(truth);
    double et = 0, er = 0;
    for (unsigned i = 0; i < 3; ++i) et += std::pow(est[i] - gt[i], 2);
    for (unsigned i = 3; i < 6; ++i) er += std::pow(est[i] - gt[i], 2);
    EXPECT_LT(std::sqrt(et / 3), max_t[id]) << "id " << id;
    EXPECT_LT(std::sqrt(er / 3), max_r[id]) << "id " << id;
  }
  // ViSP 3.5's detector (bundled libapriltag 3.1.1) recorded its corners, unshifted, beside the
  // renders: ours are the same plus ViSP's half-pixel convention. (The projections of the true
  // poses sit 0.5 to 1 px from either: the renderer centres its pixels at +0.5 too.)
  std::ifstream recorded(dir / (std::string("corners_") +
                                std::string(GetParam().file).substr(0, 8) + ".txt"));
  ASSERT_TRUE(recorded.good());
  int id = 0;
  while (recorded >> id) {
    ASSERT_GE(id, 0);
    ASSERT_LT(id, 5);
    for (std::size_t k = 0; k < 4; ++k) {
      double u = 0, v = 0;
      recorded >> u >> v;
      const auto& c = detections[static_cast<std::size_t>(id)].corners[k];
      EXPECT_NEAR(c.get_u(), u - 0.5, 0.005) << "id " << id;
      EXPECT_NEAR(c.get_v(), v - 0.5, 0.005) << "id " << id;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllFamilies, BenchmarkRenders,
    ::testing::Values(BenchmarkCase{TagFamily::k16h5, "tag16_05_640x480.png"},
                      BenchmarkCase{TagFamily::k25h9, "tag25_09_640x480.png"},
                      BenchmarkCase{TagFamily::k36h11, "tag36_11_640x480.png"},
                      BenchmarkCase{TagFamily::kCircle21h7, "tag21_07_640x480.png"},
                      BenchmarkCase{TagFamily::kCircle49h12, "tag49_12_640x480.png"},
                      BenchmarkCase{TagFamily::kCustom48h12, "tag48_12_640x480.png"},
                      BenchmarkCase{TagFamily::kStandard41h12, "tag41_12_640x480.png"},
                      BenchmarkCase{TagFamily::kStandard52h13, "tag52_13_640x480.png"}),
    [](const auto& info) { return std::string(family_name(info.param.family)); });

// --- vpImageSimulator renders at random poses -----------------------------------------------------

// Worst corner error, px, of the detector over seeded random poses of a 5 cm 36h11 tag
// 0.25 to 0.5 m from a 600 px camera (tag edges 60 to 120 px), up to ~34 deg of tilt, any roll.
double worst_corner_error_px(bool refine_corners) {
  const vpCameraParameters cam(600, 600, 320, 240);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  TagDetectorConfig config;
  config.refine_corners = refine_corners;
  TagDetector detector(config);
  constexpr double kSize = 0.05;
  double worst = 0.0;
  for (int k = 0; k < 12; ++k) {
    const double z = 0.25 + 0.125 * (unit(rng) + 1.0);
    const vpHomogeneousMatrix c_M_t =
        vpHomogeneousMatrix(0.04 * unit(rng), 0.03 * unit(rng), z, M_PI, 0, 0) *
        vpHomogeneousMatrix(0, 0, 0, 0.6 * unit(rng), 0.6 * unit(rng), M_PI * unit(rng));
    const int id = k * 37 % 587;
    const auto image = internal::render_tags({{TagFamily::k36h11, id, kSize, c_M_t}}, cam);
    const auto detections = detector.detect(image);
    if (detections.size() != 1u || detections[0].id != id) {
      ADD_FAILURE() << "pose " << k << ": " << detections.size() << " detections";
      continue;
    }
    const auto expected = project_corners(c_M_t, kSize, cam);
    for (std::size_t c = 0; c < 4; ++c) {
      worst = std::max(worst, vpImagePoint::distance(detections[0].corners[c], expected[c]));
    }
    vpPoint origin(0, 0, 0);
    origin.project(c_M_t);
    vpImagePoint centre;
    vpMeterPixelConversion::convertPoint(cam, origin.get_x(), origin.get_y(), centre);
    worst = std::max(worst, vpImagePoint::distance(detections[0].center, centre));
  }
  return worst;
}

TEST(SyntheticRenders, RefinedCornersWithinPointTwoPixelOfTheProjection) {
  const double worst = worst_corner_error_px(true);
  RecordProperty("worst_corner_error_px", std::to_string(worst));
  EXPECT_LT(worst, 0.2);
}

TEST(SyntheticRenders, LibapriltagCornersWithinAThirdOfAPixelOfTheProjection) {
  // Without vbc's refinement: libapriltag reads whole pixels along each edge normal, so its
  // corners carry 0.1 to 0.3 px of error on such renders (0.33 px worst over 40 poses).
  const double worst = worst_corner_error_px(false);
  RecordProperty("worst_corner_error_px", std::to_string(worst));
  EXPECT_LT(worst, 0.35);
}

// The same render with its grey levels squeezed into [lo, lo + span].
vpImage<unsigned char> with_contrast(const vpImage<unsigned char>& image, int lo, int span) {
  vpImage<unsigned char> out(image.getHeight(), image.getWidth());
  for (unsigned k = 0; k < image.getSize(); ++k) {
    out.bitmap[k] = static_cast<unsigned char>(lo + (image.bitmap[k] * span + 127) / 255);
  }
  return out;
}

TEST(SyntheticRenders, TheContrastFloorDecidesWhetherAFaintTagIsFound) {
  // libapriltag leaves out of quad detection every tile whose neighbourhood spans less than
  // min_white_black_diff: a tag printed at 15 grey levels of contrast is found with the
  // default floor of 5 and is invisible with a floor of 20.
  const vpCameraParameters cam(600, 600, 320, 240);
  const vpHomogeneousMatrix c_M_t(0.01, -0.01, 0.4, M_PI, 0.2, 0.3);
  const auto faint = with_contrast(internal::render_tags({{TagFamily::k36h11, 7, 0.05, c_M_t}}, cam),
                                   100, 15);
  TagDetector default_floor;
  const auto found = default_floor.detect(faint);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, 7);
  TagDetectorConfig c;
  c.min_white_black_diff = 20;
  EXPECT_TRUE(TagDetector(c).detect(faint).empty());
}

TEST(SyntheticRenders, ARaisedContrastFloorKeepsTheCornersOfNoisyRenders) {
  // Sensor-like noise (sigma 2 grey levels) passes the default floor in flat regions; the
  // raised floor of the closed loop must find the same tags at the same corners.
  const vpCameraParameters cam(280, 280, 159.5, 119.5);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  TagDetector default_floor;
  TagDetectorConfig c;
  c.min_white_black_diff = 20;
  TagDetector raised(c);
  for (int k = 0; k < 6; ++k) {
    const vpHomogeneousMatrix c_M_t =
        vpHomogeneousMatrix(0.02 * unit(rng), 0.02 * unit(rng), 0.12 + 0.08 * (unit(rng) + 1),
                            M_PI, 0, 0) *
        vpHomogeneousMatrix(0, 0, 0, 0.4 * unit(rng), 0.4 * unit(rng), M_PI * unit(rng));
    auto image = with_contrast(
        internal::render_tags({{TagFamily::k36h11, 3 + k, 0.03, c_M_t}}, cam, 320, 240, 128), 30, 190);
    for (unsigned p = 0; p < image.getSize(); ++p) {
      image.bitmap[p] = static_cast<unsigned char>(std::clamp(image.bitmap[p] + noise(rng), 0.0, 255.0));
    }
    const auto expected = default_floor.detect(image);
    ASSERT_EQ(expected.size(), 1u) << "pose " << k;
    SCOPED_TRACE("pose " + std::to_string(k));
    expect_same_tags(raised.detect(image), expected, 0.05);
  }
}

TEST(SyntheticRenders, SeveralFamiliesInOneImage) {
  const vpCameraParameters cam(600, 600, 320, 240);
  TagDetectorConfig c;
  c.families = {TagFamily::k36h11, TagFamily::k16h5, TagFamily::kCircle21h7};
  TagDetector detector(c);
  const vpHomogeneousMatrix facing(0, 0, 0, M_PI, 0, 0);
  const auto image = internal::render_tags(
      {{TagFamily::k36h11, 5, 0.06, vpHomogeneousMatrix(-0.12, 0, 0.6, 0, 0, 0) * facing},
       {TagFamily::k16h5, 9, 0.06, vpHomogeneousMatrix(0.0, 0, 0.6, 0, 0, 0) * facing},
       {TagFamily::kCircle21h7, 11, 0.06, vpHomogeneousMatrix(0.12, 0, 0.6, 0, 0, 0) * facing}},
      cam);
  const auto detections = detector.detect(image);
  ASSERT_EQ(detections.size(), 3u);
  EXPECT_EQ(detections[0].family, TagFamily::k16h5);
  EXPECT_EQ(detections[0].id, 9);
  EXPECT_EQ(detections[1].family, TagFamily::k36h11);
  EXPECT_EQ(detections[1].id, 5);
  EXPECT_EQ(detections[2].family, TagFamily::kCircle21h7);
  EXPECT_EQ(detections[2].id, 11);
}

}  // namespace
}  // namespace vbc::perception
