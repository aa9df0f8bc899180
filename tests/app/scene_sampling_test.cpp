// Scene families: what an episode seed draws (app/io/scene_sampling.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include <opencv2/imgproc.hpp>
#include <visp3/core/vpThetaUVector.h>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/io/scene_sampling.hpp"

namespace {

using namespace vbc;
using app::Scenario;

Scenario scenario(const std::string& name) {
  return app::load_scenario(std::string(VBC_ASSETS_DIR) + "/scenarios/" + name + ".yaml");
}

// The hue of an RGB colour in degrees, by OpenCV (an implementation independent of vbc's).
double hue_of(const sim::Rgb& c) {
  cv::Mat3f px(1, 1, cv::Vec3f(float(c[2]), float(c[1]), float(c[0])));  // BGR
  cv::Mat3f hsv;
  cv::cvtColor(px, hsv, cv::COLOR_BGR2HSV);
  return hsv(0, 0)[0];
}

double saturation_of(const sim::Rgb& c) {
  const double hi = std::max({c[0], c[1], c[2]}), lo = std::min({c[0], c[1], c[2]});
  return hi > 0 ? (hi - lo) / hi : 0;
}

std::vector<const sim::ObjectConfig*> task_objects(const sim::SimConfig& cell) {
  std::vector<const sim::ObjectConfig*> out;
  for (const auto& o : cell.objects) {
    if (!o.distractor) out.push_back(&o);
  }
  return out;
}

void expect_same(const app::EpisodeScene& a, const app::EpisodeScene& b) {
  ASSERT_EQ(a.cell.objects.size(), b.cell.objects.size());
  for (std::size_t i = 0; i < a.cell.objects.size(); ++i) {
    const sim::ObjectConfig &x = a.cell.objects[i], &y = b.cell.objects[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.class_name, y.class_name);
    EXPECT_EQ(x.tag.id, y.tag.id);
    EXPECT_EQ(x.distractor, y.distractor);
    EXPECT_EQ(x.size, y.size);
    EXPECT_EQ(x.color, y.color);
    for (unsigned r = 0; r < 3; ++r) {
      for (unsigned c = 0; c < 4; ++c) EXPECT_EQ(x.w_M_o[r][c], y.w_M_o[r][c]);
    }
  }
  for (std::size_t k = 0; k < a.cell.bins.size(); ++k) {
    for (unsigned r = 0; r < 3; ++r) {
      for (unsigned c = 0; c < 4; ++c) EXPECT_EQ(a.cell.bins[k].w_M_k[r][c], b.cell.bins[k].w_M_k[r][c]);
    }
  }
  for (std::size_t k = 0; k < a.cameras.size(); ++k) {
    for (unsigned r = 0; r < 3; ++r) {
      for (unsigned c = 0; c < 4; ++c) EXPECT_EQ(a.cameras[k].view.w_M_c[r][c], b.cameras[k].view.w_M_c[r][c]);
    }
  }
}

TEST(SceneSampling, HsvToRgbAgreesWithOpenCv) {
  for (double h = 0; h < 360; h += 7.5) {
    for (double s : {0.3, 0.7, 1.0}) {
      for (double v : {0.4, 1.0}) {
        cv::Mat3f hsv(1, 1, cv::Vec3f(float(h), float(s), float(v)));
        cv::Mat3f bgr;
        cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
        const sim::Rgb rgb = app::hsv_to_rgb(h, s, v);
        EXPECT_NEAR(rgb[0], bgr(0, 0)[2], 1e-5) << h << " " << s << " " << v;
        EXPECT_NEAR(rgb[1], bgr(0, 0)[1], 1e-5);
        EXPECT_NEAR(rgb[2], bgr(0, 0)[0], 1e-5);
      }
    }
  }
}

TEST(SceneSampling, TheSeedAloneDecidesTheScene) {
  for (const char* name : {"family_train", "heldout_palette", "heldout_layout", "sort3"}) {
    SCOPED_TRACE(name);
    const Scenario s = scenario(name);
    const app::EpisodeScene first = app::sample_scene(s, 7);
    for (std::uint64_t other = 0; other < 5; ++other) (void)app::sample_scene(s, other);  // no hidden state
    expect_same(first, app::sample_scene(s, 7));
    const app::EpisodeScene next = app::sample_scene(s, 8);
    EXPECT_NE(first.cell.objects.front().w_M_o[0][3], next.cell.objects.front().w_M_o[0][3]);
  }
}

TEST(SceneSampling, TrainingFamilyDrawsWhatItsFileSays) {
  const Scenario s = scenario("family_train");
  std::map<std::size_t, int> counts;
  int distractors = 0;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    SCOPED_TRACE(seed);
    const app::EpisodeScene e = app::sample_scene(s, seed);
    const auto objects = task_objects(e.cell);
    ++counts[objects.size()];
    ASSERT_GE(objects.size(), 1u);
    ASSERT_LE(objects.size(), 3u);
    std::set<std::string> classes;
    std::set<int> ids;
    for (const sim::ObjectConfig* o : objects) {
      classes.insert(o->class_name);
      EXPECT_TRUE(ids.insert(o->tag.id).second) << "tag ids are distinct";
      EXPECT_GE(o->tag.id, 20);
      EXPECT_LE(o->tag.id, 59);
      const double hue = hue_of(o->color);  // colour jitter is off in this family
      EXPECT_FALSE(hue > 90.5 && hue < 149.5) << hue;
      EXPECT_FALSE(hue > 270.5 && hue < 329.5) << hue;
      EXPECT_GE(saturation_of(o->color), 0.35 - 1e-9);
      EXPECT_GE(o->w_M_o[0][3], 0.29 - 1e-9);
      EXPECT_LE(o->w_M_o[0][3], 0.47 + 1e-9);
      EXPECT_GE(o->w_M_o[1][3], -0.20 - 1e-9);
      EXPECT_LE(o->w_M_o[1][3], 0.22 + 1e-9);
    }
    EXPECT_EQ(classes.size(), objects.size()) << "up to three objects: one per class";
    for (const auto& o : e.cell.objects) distractors += o.distractor;
    EXPECT_NO_THROW(e.cell.validate());
    // Bins and the scene camera moved, within the stated bounds.
    for (std::size_t b = 0; b < e.cell.bins.size(); ++b) {
      const vpHomogeneousMatrix d = s.sim.bins[b].w_M_k.inverse() * e.cell.bins[b].w_M_k;
      EXPECT_LE(std::hypot(e.cell.bins[b].w_M_k[0][3] - s.sim.bins[b].w_M_k[0][3],
                           e.cell.bins[b].w_M_k[1][3] - s.sim.bins[b].w_M_k[1][3]),
                0.015 * std::sqrt(2.0) + 1e-9);
      EXPECT_LE(vpThetaUVector(d.getRotationMatrix()).getTheta(), 0.08 + 1e-9);
    }
    const vpHomogeneousMatrix d = s.cameras[0].view.w_M_c.inverse() * e.cameras[0].view.w_M_c;
    EXPECT_LE(vpThetaUVector(d.getRotationMatrix()).getTheta(), 0.02 + 1e-9);
    for (unsigned k = 0; k < 3; ++k) {
      EXPECT_LE(std::fabs(e.cameras[0].view.w_M_c[k][3] - s.cameras[0].view.w_M_c[k][3]), 0.015 + 1e-9);
    }
  }
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
  EXPECT_GT(counts[3], 0);
  EXPECT_GT(distractors, 0);
}

TEST(SceneSampling, HeldOutFamiliesDrawWhatTrainingNever) {
  const Scenario palette = scenario("heldout_palette");
  const auto& colours = palette.randomisation.colors.palette;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const app::EpisodeScene e = app::sample_scene(palette, seed);
    for (const auto& o : e.cell.objects) {
      EXPECT_NE(std::find(colours.begin(), colours.end(), o.color), colours.end());
      // Outside the training draw: a held-out hue band, or below its saturation.
      const double hue = hue_of(o.color);
      EXPECT_TRUE((hue >= 90 && hue <= 150) || (hue >= 270 && hue <= 330) || saturation_of(o.color) < 0.35)
          << hue;
      if (o.distractor) {
        EXPECT_EQ(o.shape, sim::ObjectShape::kSphere);
      } else {
        EXPECT_GE(o.tag.id, 60);
      }
    }
  }
  const Scenario layout = scenario("heldout_layout");
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const app::EpisodeScene e = app::sample_scene(layout, seed);
    const auto objects = task_objects(e.cell);
    ASSERT_EQ(objects.size(), 4u);
    std::map<std::string, int> per_class;
    for (const sim::ObjectConfig* o : objects) ++per_class[o->class_name];
    for (const auto& [cls, n] : per_class) EXPECT_LE(n, 2) << cls << ": classes in shuffled rounds";
  }
}

TEST(SceneSampling, FamilyKeysDoNotMoveWhatTheScenarioDrewBefore) {
  const Scenario plain = scenario("sort3");
  Scenario moved = plain;
  moved.randomisation.camera_shift = 0.02;
  moved.randomisation.camera_turn = 0.03;
  moved.randomisation.bin_shift = 0.0;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    app::EpisodeScene a = app::sample_scene(plain, seed), b = app::sample_scene(moved, seed);
    b.cameras = a.cameras;
    expect_same(a, b);
    const app::EpisodeScene c = app::sample_scene(moved, seed);
    EXPECT_NE(c.cameras[0].view.w_M_c[0][3], a.cameras[0].view.w_M_c[0][3]);
    EXPECT_EQ(c.cameras[1].view.w_M_c[0][3], a.cameras[1].view.w_M_c[0][3]) << "the wrist camera rides the arm";
  }
}

TEST(SceneSampling, AFamilyNeedsTagIdsForItsObjects) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vbc_scene_sampling_test";
  std::filesystem::create_directories(dir);
  std::ifstream in(std::string(VBC_ASSETS_DIR) + "/scenarios/family_train.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("  tag_ids: [20, 59]");
  ASSERT_NE(at, std::string::npos);
  std::string bad = text;
  bad.replace(at, std::string("  tag_ids: [20, 59]").size(), "  tag_ids: [20, 21]");
  std::string urdf = std::string(VBC_ASSETS_DIR) + "/arm/vbc_arm.urdf";
  const auto u = bad.find("../arm/vbc_arm.urdf");
  bad.replace(u, std::string("../arm/vbc_arm.urdf").size(), urdf);
  const auto file = dir / "too_few_ids.yaml";
  std::ofstream(file) << bad;
  try {
    app::load_scenario(file.string());
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("randomisation.tag_ids"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
