#include "vbc/perception/tag_family.hpp"

#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vbc::perception {
namespace {

TEST(TagFamily, AcceptsEveryDocumentedSpelling) {
  EXPECT_EQ(parse_tag_family("36h11"), TagFamily::k36h11);
  EXPECT_EQ(parse_tag_family("tag36h11"), TagFamily::k36h11);
  EXPECT_EQ(parse_tag_family("TAG36H11"), TagFamily::k36h11);
  EXPECT_EQ(parse_tag_family("16h5"), TagFamily::k16h5);
  EXPECT_EQ(parse_tag_family("25h9"), TagFamily::k25h9);
  EXPECT_EQ(parse_tag_family("tagCircle21h7"), TagFamily::kCircle21h7);
  EXPECT_EQ(parse_tag_family("circle49h12"), TagFamily::kCircle49h12);
  EXPECT_EQ(parse_tag_family("Custom48h12"), TagFamily::kCustom48h12);
  EXPECT_EQ(parse_tag_family("standard41h12"), TagFamily::kStandard41h12);
  EXPECT_EQ(parse_tag_family("tagStandard52h13"), TagFamily::kStandard52h13);
}

TEST(TagFamily, NamesRoundTrip) {
  for (const auto f : kAllTagFamilies) EXPECT_EQ(parse_tag_family(family_name(f)), f);
}

TEST(TagFamily, UnknownFamilyNamesTheValueAndTheChoices) {
  try {
    parse_tag_family("36h10x");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'36h10x'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("standard52h13"));
  }
}

TEST(TagFamily, BlackSquareFractionsMatchTheFamilyLayouts) {
  // Black edge / full width from the AprilTag 3 family layouts.
  EXPECT_DOUBLE_EQ(black_square_fraction(TagFamily::k36h11), 0.8);
  EXPECT_DOUBLE_EQ(black_square_fraction(TagFamily::k16h5), 0.75);
  EXPECT_DOUBLE_EQ(black_square_fraction(TagFamily::k25h9), 7.0 / 9.0);
  EXPECT_DOUBLE_EQ(black_square_fraction(TagFamily::kCircle49h12), 5.0 / 11.0);
}

}  // namespace
}  // namespace vbc::perception
