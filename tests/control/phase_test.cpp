#include "vbc/control/phase.hpp"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace vbc::control {
namespace {

TEST(Phase, LabelsAreTheDocumentedActionClassesInOrder) {
  const std::vector<std::string> expected = {"approach", "pre_grasp", "descend",
                                             "grasp",    "lift",      "transport",
                                             "place",    "release",   "retreat"};
  ASSERT_EQ(expected.size(), kPhaseCount);
  Phase p = Phase::kApproach;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(phase_name(p), expected[i]);
    EXPECT_EQ(find_phase(expected[i]), p);
    const auto next = next_phase(p);
    if (i + 1 < expected.size()) {
      ASSERT_TRUE(next.has_value());
      p = *next;
    } else {
      EXPECT_FALSE(next.has_value());
    }
  }
}

TEST(Phase, UnknownLabelIsNotAPhase) {
  EXPECT_FALSE(find_phase("Approach").has_value());
  EXPECT_FALSE(find_phase("").has_value());
}

}  // namespace
}  // namespace vbc::control
