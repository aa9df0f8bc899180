#include "vbc/perception/scene_estimator.hpp"

#include <random>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/core/vpMeterPixelConversion.h>

#include "vbc/perception/tag_pose.hpp"

namespace vbc::perception {
namespace {

using ::testing::HasSubstr;

const vpCameraParameters kCam(600, 600, 320, 240);

std::string validate_message(const SceneRegistry& r) {
  try {
    r.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TagMount mount(int id, double size, const vpHomogeneousMatrix& t_M_o = {}) {
  TagMount m;
  m.id = id;
  m.size_m = size;
  m.t_M_o = t_M_o;
  return m;
}

// An observation of tag `m` on an item at c_M_o, from its projected corners (plus noise).
TagObservation observe(const TagMount& m, const vpHomogeneousMatrix& c_M_o, std::mt19937* rng = nullptr,
                       double noise_px = 0.0) {
  TagObservation obs;
  obs.family = m.family;
  obs.id = m.id;
  const vpHomogeneousMatrix c_M_t = c_M_o * m.t_M_o.inverse();
  const auto points = tag_corner_points(m.size_m);
  std::normal_distribution<double> noise(0.0, noise_px);
  for (std::size_t k = 0; k < 4; ++k) {
    vpPoint p = points[k];
    p.project(c_M_t);
    double u = 0, v = 0;
    vpMeterPixelConversion::convertPoint(kCam, p.get_x(), p.get_y(), u, v);
    if (rng) {
      u += noise(*rng);
      v += noise(*rng);
    }
    obs.corners[k].set_uv(u, v);
  }
  const auto pose = estimate_tag_pose(obs.corners, kCam, m.size_m);
  obs.c_M_t = pose.c_M_t;
  obs.reprojection_rms_px = pose.reprojection_rms_px;
  return obs;
}

double translation_error(const vpHomogeneousMatrix& a, const vpHomogeneousMatrix& b) {
  return (a.getTranslationVector() - b.getTranslationVector()).frobeniusNorm();
}

// A 6 cm cube with tags on its top (+z) and front (-y) faces; the object frame at its centre.
SceneItem cube(const std::string& name, int top_id, int front_id) {
  SceneItem item;
  item.name = name;
  item.class_name = "cube";
  // Tag frames: z out of the face. Top: the tag frame is the cube frame raised 3 cm.
  item.tags.push_back(mount(top_id, 0.05, vpHomogeneousMatrix(0, 0, -0.03, 0, 0, 0)));
  // Front face: tag z along the cube's -y, i.e. the cube frame is the tag frame rotated.
  const vpHomogeneousMatrix o_M_front(0, -0.03, 0, M_PI / 2, 0, 0);
  item.tags.push_back(mount(front_id, 0.05, o_M_front.inverse()));
  return item;
}

TEST(SceneRegistry, ATagNamedTwiceIsAnError) {
  SceneRegistry r;
  r.items.push_back(cube("red", 1, 2));
  SceneItem bin;
  bin.name = "left_bin";
  bin.kind = SceneItemKind::kBin;
  bin.tags.push_back(mount(2, 0.08));
  r.items.push_back(bin);
  EXPECT_EQ(validate_message(r),
            "tag 36h11 id 2 is named twice: by object 'red' and by bin 'left_bin'");
  r.items.back().tags[0].family = TagFamily::k25h9;  // another family: no clash
  EXPECT_EQ(validate_message(r), "");
  r.world_tag = mount(1, 0.1);
  EXPECT_THAT(validate_message(r), HasSubstr("by the world reference and by object 'red'"));
}

TEST(SceneRegistry, OtherViolations) {
  SceneRegistry r;
  r.items.push_back(cube("a", 1, 2));
  r.items.push_back(cube("a", 3, 4));
  EXPECT_THAT(validate_message(r), HasSubstr("'a' is used twice"));
  r.items.pop_back();
  r.items[0].tags[0].size_m = 0.0;
  EXPECT_THAT(validate_message(r), HasSubstr("size = 0.000000. Violated constraint: size > 0"));
  r.items[0].tags[0].size_m = 0.05;
  r.items[0].tags[1].id = -3;
  EXPECT_THAT(validate_message(r), HasSubstr("tag id -3 < 0"));
  r.items[0].tags.clear();
  EXPECT_THAT(validate_message(r), HasSubstr("object 'a' has no tag"));
  r.items[0].name = "";
  EXPECT_THAT(validate_message(r), HasSubstr("empty name"));
}

TEST(SceneEstimator, OneTagGivesThePoseThroughTheMount) {
  SceneRegistry r;
  r.items.push_back(cube("red", 1, 2));
  const SceneEstimator estimator(r, kCam);
  const vpHomogeneousMatrix c_M_o(0.02, -0.01, 0.45, 2.6, 0.3, 0.2);
  const auto scene = estimator.estimate({observe(r.items[0].tags[0], c_M_o)});
  ASSERT_EQ(scene.items.size(), 1u);
  EXPECT_EQ(scene.items[0].name, "red");
  EXPECT_EQ(scene.items[0].class_name, "cube");
  EXPECT_EQ(scene.items[0].tag_ids, std::vector<int>{1});
  EXPECT_LT(translation_error(scene.items[0].c_M_o, c_M_o), 1e-6);
  EXPECT_LT(rotation_distance_rad(scene.items[0].c_M_o, c_M_o), 1e-5);
  EXPECT_FALSE(scene.items[0].w_M_o.has_value());
  EXPECT_FALSE(scene.c_M_w.has_value());
}

TEST(SceneEstimator, TwoTagsFuseIntoABetterPose) {
  SceneRegistry r;
  r.items.push_back(cube("red", 1, 2));
  const SceneEstimator estimator(r, kCam);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double fused_sum = 0.0, top_sum = 0.0, front_sum = 0.0;
  constexpr int kTrials = 30;
  for (int k = 0; k < kTrials; ++k) {
    // Seen from above and in front, so both faces are visible, 0.4 to 0.6 m away.
    const vpHomogeneousMatrix c_M_o =
        vpHomogeneousMatrix(0.05 * unit(rng), 0.05 * unit(rng), 0.5 + 0.1 * unit(rng), 0, 0, 0) *
        vpHomogeneousMatrix(0, 0, 0, 2.4 + 0.2 * unit(rng), 0.2 * unit(rng), 0.3 * unit(rng));
    const auto top = observe(r.items[0].tags[0], c_M_o, &rng, 0.3);
    const auto front = observe(r.items[0].tags[1], c_M_o, &rng, 0.3);
    const auto fused = estimator.estimate({top, front});
    ASSERT_EQ(fused.items.size(), 1u);
    EXPECT_EQ(fused.items[0].tag_ids.size(), 2u);
    fused_sum += rotation_distance_rad(fused.items[0].c_M_o, c_M_o);
    top_sum += rotation_distance_rad(estimator.estimate({top}).items[0].c_M_o, c_M_o);
    front_sum += rotation_distance_rad(estimator.estimate({front}).items[0].c_M_o, c_M_o);
    EXPECT_LT(fused.items[0].reprojection_rms_px, 1.0) << k;
  }
  // The eight corners of two non-coplanar faces beat either face alone.
  EXPECT_LT(fused_sum, 0.75 * std::min(top_sum, front_sum));
  RecordProperty("mean_rotation_error_rad",
                 "fused " + std::to_string(fused_sum / kTrials) + ", top alone " +
                     std::to_string(top_sum / kTrials) + ", front alone " +
                     std::to_string(front_sum / kTrials));
}

TEST(SceneEstimator, TheWorldTagGivesWorldPoses) {
  SceneRegistry r;
  r.items.push_back(cube("red", 1, 2));
  // The world frame 10 cm along the reference tag's x axis.
  r.world_tag = mount(0, 0.08, vpHomogeneousMatrix(-0.1, 0, 0, 0, 0, 0));
  const vpHomogeneousMatrix c_M_w(0.05, 0.02, 0.6, 2.8, 0.1, 0.3);
  const vpHomogeneousMatrix w_M_o(0.15, 0.05, 0.03, 0, 0, 0.7);
  const vpHomogeneousMatrix c_M_o = c_M_w * w_M_o;
  const vpHomogeneousMatrix c_M_tw = c_M_w * r.world_tag->t_M_o.inverse();
  const auto world = observe(mount(0, 0.08), c_M_tw);
  const SceneEstimator estimator(r, kCam);
  const auto scene = estimator.estimate({world, observe(r.items[0].tags[0], c_M_o)});
  ASSERT_TRUE(scene.world_tag_seen);
  ASSERT_TRUE(scene.c_M_w.has_value());
  EXPECT_LT(translation_error(*scene.c_M_w, c_M_w), 1e-6);
  ASSERT_EQ(scene.items.size(), 1u);
  ASSERT_TRUE(scene.items[0].w_M_o.has_value());
  EXPECT_LT(translation_error(*scene.items[0].w_M_o, w_M_o), 1e-6);
  EXPECT_LT(rotation_distance_rad(*scene.items[0].w_M_o, w_M_o), 1e-5);
}

TEST(SceneEstimator, ACalibratedCameraPoseStandsInForTheWorldTag) {
  SceneRegistry r;
  r.items.push_back(cube("red", 1, 2));
  r.world_tag = mount(0, 0.08);
  const vpHomogeneousMatrix s_M_w(0.0, 0.1, 0.8, 2.5, 0.0, 0.0);
  const vpHomogeneousMatrix w_M_o(0.1, 0.0, 0.03, 0, 0, 0);
  const SceneEstimator estimator(r, kCam, s_M_w);
  const auto scene = estimator.estimate({observe(r.items[0].tags[0], s_M_w * w_M_o)});
  EXPECT_FALSE(scene.world_tag_seen);
  ASSERT_TRUE(scene.items[0].w_M_o.has_value());
  EXPECT_LT(translation_error(*scene.items[0].w_M_o, w_M_o), 1e-6);
}

TEST(SceneEstimator, IgnoresUnknownTagsAndFamilies) {
  SceneRegistry r;
  r.items.push_back(cube("red", 1, 2));
  const SceneEstimator estimator(r, kCam);
  auto other = observe(mount(1, 0.05), vpHomogeneousMatrix(0, 0, 0.5, M_PI, 0, 0));
  other.family = TagFamily::k16h5;  // same id, another family
  const auto stranger = observe(mount(9, 0.05), vpHomogeneousMatrix(0.1, 0, 0.5, M_PI, 0, 0));
  EXPECT_TRUE(estimator.estimate({other, stranger}).items.empty());
}

TEST(SceneEstimator, RejectsAnInvalidRegistry) {
  SceneRegistry r;
  r.items.push_back(cube("red", 1, 1));
  EXPECT_THROW(SceneEstimator(r, kCam), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::perception
