// Bad input: each gives a clear error naming the file, the field and the value.

#include <cstdio>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/sim/world.hpp"

namespace vbc::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kData = std::string(VBC_TESTDATA_DIR) + "/sim/";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument thrown)";
}

SimConfig with_urdf(const std::string& urdf) {
  SimConfig c;
  c.arm.urdf_path = urdf;
  return c;
}

TEST(BadInput, UrdfWithAMissingLink) {
  const std::string msg = error_of([] { World w(with_urdf(kData + "missing_link.urdf")); });
  EXPECT_THAT(msg, AllOf(HasSubstr("missing_link.urdf"), HasSubstr("could not parse")));
}

TEST(BadInput, UrdfWithAnImpossibleInertia) {
  const std::string msg = error_of([] { World w(with_urdf(kData + "bad_inertia.urdf")); });
  EXPECT_THAT(msg, AllOf(HasSubstr("bad_inertia.urdf"), HasSubstr("link 'upper'"),
                         HasSubstr("(0.001, 0.001, 0.01"), HasSubstr("Violated constraint")));
}

TEST(BadInput, UrdfThatDoesNotExist) {
  EXPECT_THAT(error_of([] { World w(with_urdf(kData + "nope.urdf")); }),
              AllOf(HasSubstr("nope.urdf"), HasSubstr("cannot open")));
}

TEST(BadInput, UnknownYamlKey) {
  EXPECT_THAT(error_of([] { app::load_scenario(kData + "unknown_key.yaml"); }),
              AllOf(HasSubstr("unknown_key.yaml"), HasSubstr("objects[0].colour"),
                    HasSubstr("[1, 0, 0]"), HasSubstr("a known field")));
}

// tests/fuzz/regressions/scenario/list_as_key.yaml: yaml-cpp's bad conversion escaped.
TEST(BadInput, AListAsAKey) {
  const std::string file = ::testing::TempDir() + "vbc_list_as_key.yaml";
  std::ofstream(file) << "? [a]\n: 1\n";
  EXPECT_THAT(error_of([&] { app::load_scenario(file); }),
              AllOf(HasSubstr("vbc_list_as_key.yaml"), HasSubstr("[a] = 1"),
                    HasSubstr("a field name, not a list or mapping")));
  std::remove(file.c_str());
}

TEST(BadInput, OverlappingObjects) {
  EXPECT_THAT(error_of([] { app::load_scenario(kData + "overlapping.yaml"); }),
              AllOf(HasSubstr("overlapping.yaml"), HasSubstr("objects[1].pose"),
                    HasSubstr("(0.4, 0.02)"), HasSubstr("no overlap with objects[0] 'box1'")));
}

TEST(BadInput, UnreachableBin) {
  // The file parses; building its world finds the bin out of reach.
  const app::Scenario s = app::load_scenario(kData + "unreachable_bin.yaml");
  EXPECT_THAT(error_of([&] { World w(s.sim); }),
              AllOf(HasSubstr("bins[0].pose"), HasSubstr("(0.85, 0)"), HasSubstr("reach")));
}

TEST(BadInput, MissingScenarioFileAndBadValues) {
  EXPECT_THAT(error_of([] { app::load_scenario(kData + "absent.yaml"); }),
              HasSubstr("absent.yaml': no such file"));
  SimConfig c = with_urdf(std::string(VBC_ASSETS_DIR) + "/arm/vbc_arm.urdf");
  ObjectConfig o;
  o.mass = -1;
  o.w_M_o = rest_pose(o, 0.4, 0, 0);
  c.objects = {o};
  EXPECT_THAT(error_of([&] { c.validate(); }),
              HasSubstr("SimConfig::objects[0].mass = -1. Violated constraint: mass > 0"));
}

}  // namespace
}  // namespace vbc::sim
