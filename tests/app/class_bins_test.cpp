// match_classes: a learned model's classes against a scenario's bins and objects.

#include "vbc/app/io/class_bins.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vbc::app {
namespace {

using ::testing::HasSubstr;

const std::vector<std::string> kPhases = {"approach", "pre_grasp", "descend", "grasp", "lift",
                                          "transport", "place", "release", "retreat"};

policy::ModelInfo model(std::vector<std::string> objects, std::vector<std::string> actions = kPhases) {
  policy::ModelInfo m;
  m.heads = {{"object", std::move(objects)}, {"action", std::move(actions)}};
  return m;
}

Scenario sort3() { return load_scenario(std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml"); }

std::string error_of(const policy::ModelInfo& m, const Scenario& s) {
  try {
    match_classes(m, "models/x", s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ClassBins, EachClassGetsItsBinAndItsPrototypesShape) {
  const Scenario s = sort3();
  // The model's class order, not the scenario's, indexes the result.
  const ClassBins c = match_classes(model({"pen", "box", "cylinder"}), "models/x", s);
  EXPECT_EQ(c.object_head, 0);
  EXPECT_EQ(c.action_head, 1);
  ASSERT_EQ(c.bin.size(), 3u);
  EXPECT_EQ(s.sim.bins[static_cast<std::size_t>(c.bin[0])].name, "pens_bin");
  EXPECT_EQ(s.sim.bins[static_cast<std::size_t>(c.bin[1])].name, "solids_bin");
  EXPECT_EQ(s.sim.bins[static_cast<std::size_t>(c.bin[2])].name, "solids_bin");
  EXPECT_EQ(c.geometry[0].shape, sim::ObjectShape::kPen);
  EXPECT_EQ(c.geometry[2].shape, sim::ObjectShape::kCylinder);
}

TEST(ClassBins, AMismatchIsAClearError) {
  const Scenario s = sort3();
  EXPECT_THAT(error_of(model({"box", "cylinder", "pen", "mug"}), s),
              HasSubstr("no bin accepts its object class 'mug' (the bins accept [box, cylinder, pen])"));
  EXPECT_THAT(error_of(model({"box", "cylinder"}), s),
              HasSubstr("object 'green_pen' has class 'pen', not one of the model's [box, cylinder]"));
  EXPECT_THAT(error_of(model({"box", "cylinder", "pen"}, {"reach", "grip"}), s),
              HasSubstr("action classes [reach, grip] are not the skill's phases [approach, "));
  policy::ModelInfo one_head;
  one_head.heads = {{"object", {"box", "cylinder", "pen"}}};
  EXPECT_THAT(error_of(one_head, s), HasSubstr("needs both an 'object' and an 'action' head"));
  // A class a bin accepts but no object of the scenario shows: its shape is unknown.
  Scenario extra = s;
  extra.sim.bins[0].classes.push_back("sphere");
  EXPECT_THAT(error_of(model({"box", "cylinder", "pen", "sphere"}), extra),
              HasSubstr("no object of its class 'sphere' in the scenario"));
  EXPECT_THAT(error_of(model({"box"}, kPhases), s), HasSubstr("model 'models/x' does not fit scenario '"));
}

}  // namespace
}  // namespace vbc::app
