// Task extraction on synthetic tracks whose answer is known by construction.

#include "vbc/app/video/task_extraction.hpp"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vbc::app {
namespace {

using ::testing::HasSubstr;

// Two bins 0.16 x 0.16: left at (0.1, -0.4), right at (0.1, 0.4) turned by 90 degrees.
std::vector<BinRegion> two_bins() {
  return {{"left", vpHomogeneousMatrix(0.1, -0.4, 0, 0, 0, 0), 0.16, 0.16},
          {"right", vpHomogeneousMatrix(0.1, 0.4, 0, 0, 0, M_PI / 2), 0.16, 0.16}};
}

// A track at 30 fps: `home` until frame `pick`, hidden while carried, then resting at `rest`
// from frame `place` to `end` (z = rest_z unless `rest_z_offset`).
ObjectTrack carried(const std::string& name, double hx, double hy, int pick, int place, double rx,
                    double ry, int end = 300, double rest_z_offset = 0.0) {
  ObjectTrack t;
  t.object = name;
  t.rest_z = 0.02;
  for (int f = 0; f < pick; ++f) t.points.push_back({f, f / 30.0, hx, hy, 0.02});
  for (int f = place; f < end; ++f) t.points.push_back({f, f / 30.0, rx, ry, 0.02 + rest_z_offset});
  return t;
}

TEST(TaskExtraction, OrdersStepsByPlacingAndKeepsOthers) {
  const std::vector<ObjectTrack> tracks = {
      carried("a", 0.35, -0.1, 40, 120, 0.12, 0.42),   // into right, placed second
      carried("b", 0.35, 0.0, 10, 60, 0.08, -0.38),    // into left, placed first
      carried("c", 0.40, 0.1, 300, 300, 0, 0),         // never moves
  };
  const ExtractedTask task = extract_task(tracks, two_bins());
  ASSERT_EQ(task.steps.size(), 2u);
  EXPECT_EQ(task.steps[0].object, "b");
  EXPECT_EQ(task.steps[0].bin, "left");
  EXPECT_EQ(task.steps[1].object, "a");
  EXPECT_EQ(task.steps[1].bin, "right");
  // Picked just after the last sighting at home; placed at the first frame of the rest.
  EXPECT_EQ(task.steps[0].picked_frame, 10);
  EXPECT_NEAR(task.steps[0].picked_at_s, 10 / 30.0, 1e-9);
  EXPECT_EQ(task.steps[0].placed_frame, 60);
  EXPECT_NEAR(task.steps[0].placed_at_s, 2.0, 1e-9);
  EXPECT_NEAR(task.steps[1].start_x, 0.35, 1e-12);
  EXPECT_NEAR(task.steps[1].start_y, -0.1, 1e-12);
  ASSERT_EQ(task.others.size(), 1u);
  EXPECT_EQ(task.others[0].object, "c");
  EXPECT_EQ(task.others[0].reason, "not moved");
}

TEST(TaskExtraction, NoiseBelowTheMoveThresholdIsNoMove) {
  ObjectTrack t;
  t.object = "jitter";
  for (int f = 0; f < 100; ++f) t.points.push_back({f, f / 30.0, 0.3 + 0.005 * std::sin(f), 0.0, 0.02});
  const ExtractedTask task = extract_task({t}, two_bins());
  EXPECT_TRUE(task.steps.empty());
  ASSERT_EQ(task.others.size(), 1u);
  EXPECT_EQ(task.others[0].reason, "not moved");
}

TEST(TaskExtraction, AnObjectLeftOnTheTableOrHeldOverABinIsNotPlaced) {
  const ExtractedTask task = extract_task(
      {carried("moved_on_table", 0.35, 0.0, 10, 60, 0.45, 0.1),
       carried("held_over_bin", 0.35, 0.1, 10, 60, 0.1, -0.4, 300, 0.08),
       carried("just_outside", 0.35, -0.1, 10, 60, 0.1 + 0.085, -0.4)},
      two_bins());
  EXPECT_TRUE(task.steps.empty());
  ASSERT_EQ(task.others.size(), 3u);
  for (const auto& o : task.others) EXPECT_EQ(o.reason, "moved but did not end at rest in a bin") << o.object;
}

TEST(TaskExtraction, TheBinFootprintFollowsItsYaw) {
  // The right bin turned by 90 degrees: a non-square one 0.30 along its x covers world y.
  std::vector<BinRegion> bins = {{"long", vpHomogeneousMatrix(0.1, 0.4, 0, 0, 0, M_PI / 2), 0.30, 0.10}};
  const ExtractedTask task = extract_task(
      {carried("inside", 0.35, 0.0, 10, 60, 0.1, 0.4 + 0.13), carried("outside", 0.35, 0.1, 10, 60, 0.1 + 0.13, 0.4)},
      bins);
  ASSERT_EQ(task.steps.size(), 1u);
  EXPECT_EQ(task.steps[0].object, "inside");
  EXPECT_EQ(task.others.at(0).object, "outside");
}

TEST(TaskExtraction, ObjectsStartingInABinOrSeenBrieflyAreNotSteps) {
  ObjectTrack brief;
  brief.object = "brief";
  brief.points = {{0, 0, 0.3, 0, 0.02}, {1, 0.03, 0.3, 0, 0.02}};
  const ExtractedTask task =
      extract_task({carried("in_bin", 0.1, -0.4, 10, 60, 0.1, 0.4), brief}, two_bins());
  EXPECT_TRUE(task.steps.empty());
  ASSERT_EQ(task.others.size(), 2u);
  EXPECT_EQ(task.others[0].reason, "started inside a bin");
  EXPECT_THAT(task.others[1].reason, HasSubstr("seen too briefly (2 frames)"));
}

TEST(TaskExtraction, ARestTooShortIsNotAPlacing) {
  TaskExtractionConfig config;
  config.min_rest_frames = 10;
  const ExtractedTask task = extract_task({carried("late", 0.35, 0.0, 10, 295, 0.1, -0.4)}, two_bins(), config);
  EXPECT_TRUE(task.steps.empty());
  const ExtractedTask longer = extract_task({carried("late", 0.35, 0.0, 10, 285, 0.1, -0.4)}, two_bins(), config);
  ASSERT_EQ(longer.steps.size(), 1u);
}

TEST(TaskExtraction, RejectsBadInput) {
  ObjectTrack t = carried("x", 0.35, 0.0, 10, 60, 0.1, -0.4);
  std::swap(t.points[3], t.points[4]);
  EXPECT_THROW(
      {
        try {
          extract_task({t}, two_bins());
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("track of 'x': frame 3 follows frame 4"));
          throw;
        }
      },
      std::invalid_argument);
  TaskExtractionConfig config;
  config.moved_m = -1;
  try {
    extract_task({}, two_bins(), config);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("TaskExtractionConfig::moved_m = -1"));
  }
}

}  // namespace
}  // namespace vbc::app
