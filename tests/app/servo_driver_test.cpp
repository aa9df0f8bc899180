// The shared pieces of ServoDriver: place slots, the task geometry from class data, tag matching.

#include "vbc/app/loop/servo_driver.hpp"

#include <gtest/gtest.h>

namespace vbc::app {
namespace {

TEST(ServoDriver, SlotsSitSideBySideAcrossTheBin) {
  sim::BinConfig bin;
  bin.inner_size = {0.16, 0.16};
  const auto two = bin_slots(bin, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_NEAR(two[0][1][3], -0.04, 1e-12);
  EXPECT_NEAR(two[1][1][3], 0.04, 1e-12);
  EXPECT_NEAR(two[0][0][3], 0.0, 1e-12);
  const auto one = bin_slots(bin, 1);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0][1][3], 0.0, 1e-12);
  EXPECT_TRUE(bin_slots(bin, 0).empty());
}

TEST(ServoDriver, TheTaskComesFromTheShapeAndTheBin) {
  sim::ObjectConfig pen;
  pen.shape = sim::ObjectShape::kPen;
  pen.size = {0.12, 0.034, 0.0};
  sim::BinConfig bin;
  const control::SkillTask task = pick_place_task(pen, bin, vpHomogeneousMatrix(0, 0.04, 0, 0, 0, 0));
  EXPECT_NEAR(task.grasp_height, -0.017, 1e-12);  // pads around its middle
  EXPECT_NEAR(task.grasp_offset, 0.03, 1e-12);    // a quarter of its length off-centre
  ASSERT_TRUE(task.place_height.has_value());
  EXPECT_NEAR(*task.place_height, 0.027, 1e-12);  // 1 cm above the bin floor
  // The place point is the slot, seen from the bin tag in front of the bin, at tag level.
  const vpHomogeneousMatrix k_M_place = sim::bin_M_tag(bin) * task.tag_M_place;
  EXPECT_NEAR(k_M_place[0][3], 0.0, 1e-12);
  EXPECT_NEAR(k_M_place[1][3], 0.04, 1e-12);
  EXPECT_GT(sim::bin_M_tag(bin)[0][3], 0.5 * bin.inner_size[0]);  // in front of the wall

  sim::ObjectConfig box;  // round about z or square: held centred
  EXPECT_EQ(grasp_offset(box), 0.0);
}

TEST(ServoDriver, TagsMatchByFamilyAndId) {
  perception::TagDetection d;
  d.family = perception::TagFamily::k36h11;
  d.id = 7;
  EXPECT_TRUE(same_tag(d, {"tag36h11", 7, 0.03}));
  EXPECT_FALSE(same_tag(d, {"tag36h11", 8, 0.03}));
  EXPECT_FALSE(same_tag(d, {"tag25h9", 7, 0.03}));
}

}  // namespace
}  // namespace vbc::app
