// The visual-servo expert closed-loop in the simulated cell: sort3 cut down to one object of
// each grasp kind (the box; the pen, held off-centre). Success is judged by the episode runner
// from the simulation's ground truth (object at rest inside the bin that accepts its class),
// and the grasp alignment against the object's true pose.

#include "vbc/app/loop/expert_policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/loop/episode_runner.hpp"

namespace vbc::app {
namespace {

const std::string kSort3 = std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml";

// sort3 with only the named object, and a time limit fit for one pick-and-place.
Scenario only(const std::string& object) {
  Scenario s = load_scenario(kSort3);
  for (std::size_t i = 0; i < s.sim.objects.size(); ++i) {
    if (s.sim.objects[i].name != object) continue;
    s.sim.objects = {s.sim.objects[i]};
    s.regions = {s.regions[i]};
    break;
  }
  s.time_limit = 20;
  return s;
}

void expect_one_clean_pick_place(const std::string& object, std::uint64_t seed) {
  const std::filesystem::path plots =
      std::filesystem::temp_directory_path() / ("vbc_expert_test_" + object);
  std::filesystem::remove_all(plots);
  std::filesystem::create_directories(plots);
  ExpertPolicy expert;
  expert.set_plot_dir(plots);
  EpisodeRunner runner(only(object));
  const EpisodeResult r = runner.run(expert, seed);
  ASSERT_EQ(r.placed.size(), 1u);
  EXPECT_TRUE(r.success) << object << " ended " << r.placed[0].error_m << " m from its bin's centre";
  EXPECT_TRUE(r.placed[0].correct);
  EXPECT_FALSE(r.timed_out);

  ASSERT_EQ(expert.grasp_alignments().size(), 1u);
  const GraspAlignment& g = expert.grasp_alignments()[0];
  EXPECT_EQ(g.object, object);
  EXPECT_LT(g.horizontal_m, 0.003);
  EXPECT_LT(std::fabs(g.vertical_m), 0.01);
  EXPECT_LT(g.yaw_rad, 2.0 * M_PI / 180);

  expert.flush_plot();
  char name[64];
  std::snprintf(name, sizeof name, "episode_%06llu.png", static_cast<unsigned long long>(seed));
  const cv::Mat png = cv::imread((plots / name).string());
  EXPECT_EQ(png.cols, 960);
  EXPECT_EQ(png.rows, 720);
  std::filesystem::remove_all(plots);
}

TEST(ExpertPolicy, PlacesABoxInItsBin) { expect_one_clean_pick_place("red_box", 3); }

TEST(ExpertPolicy, PlacesAPenHeldOffCentreInItsBin) { expect_one_clean_pick_place("green_pen", 4); }

TEST(ExpertPolicy, RefusesAScenarioWithoutAWristCamera) {
  Scenario s = load_scenario(kSort3);
  s.cameras.erase(std::remove_if(s.cameras.begin(), s.cameras.end(),
                                 [](const ScenarioCamera& c) { return c.on_wrist; }),
                  s.cameras.end());
  ExpertPolicy expert;
  EXPECT_THROW(expert.reset(s, 0), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::app
