// The zero-order hold of a camera's detections over lost frames.

#include "vbc/app/loop/frame_hold.hpp"

#include <gtest/gtest.h>

namespace vbc::app {
namespace {

std::vector<perception::TagDetection> tags_of(int id) {
  perception::TagDetection d;
  d.id = id;
  return {d};
}

TEST(FrameHold, ALostFrameGetsTheLastDetectionsForAFewTicks) {
  FrameHold hold(2);
  std::vector<perception::TagDetection> none;
  EXPECT_FALSE(hold.update(false, none));  // nothing seen yet: nothing to hold
  auto seen = tags_of(7);
  EXPECT_TRUE(hold.update(true, seen));
  for (int k = 0; k < 2; ++k) {
    std::vector<perception::TagDetection> lost;
    EXPECT_TRUE(hold.update(false, lost)) << k;
    ASSERT_EQ(lost.size(), 1u);
    EXPECT_EQ(lost[0].id, 7);
  }
  std::vector<perception::TagDetection> third;
  EXPECT_FALSE(hold.update(false, third));  // held long enough: the features are lost
  EXPECT_TRUE(third.empty());
  // A delivered frame without tags is an observation too: held as such.
  std::vector<perception::TagDetection> empty;
  EXPECT_TRUE(hold.update(true, empty));
  std::vector<perception::TagDetection> after;
  EXPECT_TRUE(hold.update(false, after));
  EXPECT_TRUE(after.empty());
}

}  // namespace
}  // namespace vbc::app
