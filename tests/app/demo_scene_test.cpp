// Matching a scene registry to a scenario by tag, and the execution scenario from observed poses.

#include "vbc/app/video/demo_scene.hpp"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vbc/app/io/scenario_registry.hpp"

namespace vbc::app {
namespace {

using ::testing::HasSubstr;

const std::string kSort3 = std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml";

TEST(DemoScene, MatchesByTagNotByName) {
  const Scenario s = load_scenario(kSort3);
  perception::SceneRegistry r = registry_from_scenario(s.sim);
  r.items[0].name = "thing_with_tag_1";
  std::swap(r.items[0], r.items[2]);  // order differs from the scenario's
  const SceneMatch m = match_scene(r, s, "reg.yaml");
  ASSERT_EQ(m.objects.size(), 3u);
  EXPECT_EQ(m.objects[0].registry, 0u);
  EXPECT_EQ(m.objects[0].scenario, 2u);  // green_pen, tag 3
  EXPECT_EQ(m.objects[2].scenario, 0u);  // red_box, tag 1
  ASSERT_EQ(m.bins.size(), 2u);
  EXPECT_EQ(m.bins[1].scenario, 1u);
}

TEST(DemoScene, ARegistryThatDisagreesIsAClearError) {
  const Scenario s = load_scenario(kSort3);
  perception::SceneRegistry r = registry_from_scenario(s.sim);
  r.items[1].tags[0].id = 42;
  try {
    match_scene(r, s, "reg.yaml");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("scene file 'reg.yaml' disagrees with scenario"));
    EXPECT_THAT(e.what(), HasSubstr("object 'blue_can' (tags 36h11:42)"));
  }
  perception::SceneRegistry twice = registry_from_scenario(s.sim);
  twice.items[1].tags[0].id = 1;
  twice.items[0].tags[0].id = 1;
  twice.items[0].name = "other";
  EXPECT_THROW(match_scene(twice, s, "reg.yaml"), std::invalid_argument);
  perception::SceneRegistry no_world = registry_from_scenario(s.sim);
  no_world.world_tag.reset();
  EXPECT_THROW(match_scene(no_world, s, "reg.yaml"), std::invalid_argument);
}

TEST(DemoScene, ExecutionScenarioTakesTheObservedPoses) {
  const Scenario s = load_scenario(kSort3);
  const SceneMatch m = match_scene(registry_from_scenario(s.sim), s, "reg.yaml");
  ObservedScene seen;
  seen.objects = {vpHomogeneousMatrix(0.35, -0.1, 0.03, 0, 0, 0.5), std::nullopt,
                  vpHomogeneousMatrix(0.40, 0.18, 0.01, 0, 0, -0.2)};
  seen.bins = {vpHomogeneousMatrix(0.13, -0.37, 0.001, 0, 0, 0.05), std::nullopt};
  const Scenario e = execution_scenario(s, m, seen);
  ASSERT_EQ(e.sim.objects.size(), 2u);  // the never-seen can is left out
  EXPECT_EQ(e.sim.objects[0].name, "red_box");
  EXPECT_NEAR(e.sim.objects[0].w_M_o[0][3], 0.35, 1e-12);
  EXPECT_NEAR(e.sim.objects[0].w_M_o[2][3], 0.02, 1e-12);  // resting, not the observed z
  EXPECT_NEAR(std::atan2(e.sim.objects[0].w_M_o[1][0], e.sim.objects[0].w_M_o[0][0]), 0.5, 1e-9);
  EXPECT_EQ(e.sim.objects[1].name, "green_pen");
  EXPECT_NEAR(e.sim.bins[0].w_M_k[0][3], 0.13, 1e-12);
  EXPECT_NEAR(e.sim.bins[0].w_M_k[2][3], 0.0, 1e-12);
  EXPECT_NEAR(e.sim.bins[1].w_M_k[1][3], 0.38, 1e-12);  // not seen: the scenario's
  EXPECT_FALSE(e.randomisation.positions);
  EXPECT_EQ(e.randomisation.image_noise, 0.0);

  seen.objects[2] = vpHomogeneousMatrix(0.35, -0.1, 0.02, 0, 0, 0);  // on top of the box
  EXPECT_THROW(
      {
        try {
          execution_scenario(s, m, seen);
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("the poses seen in the video do not give a valid scene"));
          throw;
        }
      },
      std::invalid_argument);
}

}  // namespace
}  // namespace vbc::app
