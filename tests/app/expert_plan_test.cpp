// ExpertConfig::plan: a plan naming what the scenario lacks is refused at reset.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vbc/app/loop/expert_policy.hpp"

namespace vbc::app {
namespace {

using ::testing::HasSubstr;

const std::string kSort3 = std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml";

std::string reset_error(const std::vector<ExpertConfig::PlanStep>& plan) {
  ExpertConfig config;
  config.plan = plan;
  ExpertPolicy expert(config);
  const Scenario s = load_scenario(kSort3);
  try {
    expert.reset(s, 0);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ExpertPlan, AValidPlanIsAccepted) {
  // Against the class rule (a box into the pens' bin), and leaving the others out.
  EXPECT_EQ(reset_error({{"red_box", "pens_bin"}, {"green_pen", "solids_bin"}}), "");
  EXPECT_EQ(reset_error({}), "");
}

TEST(ExpertPlan, UnknownNamesAndRepeatsAreRefused) {
  EXPECT_THAT(reset_error({{"red_box", "solids_bin"}, {"yellow_duck", "solids_bin"}}),
              HasSubstr("ExpertConfig::plan[1] = {yellow_duck, solids_bin}. Violated constraint"));
  EXPECT_THAT(reset_error({{"red_box", "no_bin"}}), HasSubstr("ExpertConfig::plan[0] = {red_box, no_bin}"));
  EXPECT_THAT(reset_error({{"red_box", "solids_bin"}, {"red_box", "pens_bin"}}),
              HasSubstr("ExpertConfig::plan[1].object = red_box. Violated constraint: each object planned once"));
}

}  // namespace
}  // namespace vbc::app
