// The visual-servo expert closed-loop in the simulated cell: sort3 cut down to one object of
// each grasp kind (the box; the pen, held off-centre). Success is judged by the episode runner
// from the simulation's ground truth (object at rest inside the bin that accepts its class),
// and the grasp alignment against the object's true pose.

#include "vbc/app/loop/expert_policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/policy/dataset.hpp"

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

// Frames per label in one recorded episode of the expert (`dwell` s at each goal) on the box.
std::map<std::string, int> frames_per_phase(double dwell, const std::filesystem::path& dir, EpisodeResult& result) {
  std::filesystem::remove_all(dir);
  RunOptions record;
  record.record_dir = dir;
  ExpertConfig config;
  config.goal_dwell_s = dwell;
  ExpertPolicy expert(config);
  EpisodeRunner runner(only("red_box"), record);
  result = runner.run(expert, 3);
  std::map<std::string, int> count;
  const auto rows = policy::read_frames_csv(dir / "episodes" / "000000" / "frames.csv");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string& phase = rows[i].action;
    ++count[phase];
    // The first frame named after the goal of descend (place): the skill has not started
    // closing (opening) the gripper yet.
    if (dwell > 0 && i > 0 && phase != rows[i - 1].action) {
      if (phase == "grasp") {
        EXPECT_EQ(rows[i].gripper, 0.0) << "closing at descend's goal";
      }
      if (phase == "release") {
        EXPECT_EQ(rows[i].gripper, 1.0) << "opening at place's goal";
      }
    }
  }
  std::filesystem::remove_all(dir);
  return count;
}

// With goal_dwell_s the expert holds at each goal, its frames already named after the next
// phase: each phase gains one dwell of frames (the hold at the goal before it; approach the
// hold after the retreat), and the episode lasts about 9 dwells longer.
TEST(ExpertPolicy, GoalDwellHoldsAtEachGoalUnderTheNextPhasesLabel) {
  const double dwell = 0.4, fps = only("red_box").control_rate;
  const auto tmp = std::filesystem::temp_directory_path();
  EpisodeResult plain, dwelling;
  const auto before = frames_per_phase(0, tmp / "vbc_expert_dwell_0", plain);
  const auto after = frames_per_phase(dwell, tmp / "vbc_expert_dwell_1", dwelling);
  EXPECT_TRUE(plain.success);
  EXPECT_TRUE(dwelling.success);
  // A hold at each of the 9 goals, under the next phase's label: after the retreat, approach
  // (the next object's, seen in this one's window).
  EXPECT_NEAR(dwelling.duration_s - plain.duration_s, 9 * dwell, 0.5);
  for (const char* phase : {"approach", "pre_grasp", "descend", "grasp", "lift", "transport", "place", "release", "retreat"}) {
    EXPECT_NEAR(after.at(phase) - before.at(phase), dwell * fps, 5) << phase;
  }
}

TEST(ExpertPolicy, RefusesANegativeGoalDwell) {
  ExpertConfig config;
  config.goal_dwell_s = -0.1;
  EXPECT_THROW(ExpertPolicy{config}, std::invalid_argument);
}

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
