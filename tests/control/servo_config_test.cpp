#include "vbc/control/servo_config.hpp"

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vbc::control {
namespace {

using ::testing::HasSubstr;

TEST(ServoConfig, DefaultsAreValid) { EXPECT_NO_THROW(validate(ServoConfig{})); }

TEST(ServoConfig, EachViolationNamesFieldValueAndRule) {
  struct Case {
    std::function<void(ServoConfig&)> break_it;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](ServoConfig& c) { c.tag_size = -1; }, "ServoConfig::tag_size = -1. Violated constraint: tag_size > 0"},
      {[](ServoConfig& c) { c.gain_at_infinity = 0; }, "ServoConfig::gain_at_infinity = 0. Violated constraint: gain_at_infinity > 0"},
      {[](ServoConfig& c) { c.gain_at_zero = 0.1; }, "ServoConfig::gain_at_zero = 0.1. Violated constraint: gain_at_zero >= gain_at_infinity"},
      {[](ServoConfig& c) { c.gain_slope_at_zero = -2; }, "ServoConfig::gain_slope_at_zero = -2. Violated constraint: gain_slope_at_zero >= 0"},
      {[](ServoConfig& c) { c.mu = 0; }, "ServoConfig::mu = 0. Violated constraint: mu > 0"},
      {[](ServoConfig& c) { c.period = 0; }, "ServoConfig::period = 0. Violated constraint: period > 0"},
      {[](ServoConfig& c) { c.max_joint_velocity = -1; }, "ServoConfig::max_joint_velocity = -1. Violated constraint: max_joint_velocity > 0"},
      {[](ServoConfig& c) { c.max_joint_acceleration = 0; }, "ServoConfig::max_joint_acceleration = 0. Violated constraint: max_joint_acceleration > 0"},
      {[](ServoConfig& c) { c.singular_threshold = -1; }, "ServoConfig::singular_threshold = -1. Violated constraint: singular_threshold >= 0"},
      {[](ServoConfig& c) { c.max_damping = -1; }, "ServoConfig::max_damping = -1. Violated constraint: max_damping >= 0"},
      {[](ServoConfig& c) { c.joint_limit_rho = 0.7; }, "ServoConfig::joint_limit_rho = 0.7. Violated constraint: 0 < joint_limit_rho <= 0.5"},
      {[](ServoConfig& c) { c.joint_limit_rho1 = 0; }, "ServoConfig::joint_limit_rho1 = 0. Violated constraint: 0 < joint_limit_rho1 <= 1"},
      {[](ServoConfig& c) { c.joint_limit_lambda_tune = 2; }, "ServoConfig::joint_limit_lambda_tune = 2. Violated constraint: 0 <= joint_limit_lambda_tune <= 1"},
      {[](ServoConfig& c) { c.joint_limit_margin = -1; }, "ServoConfig::joint_limit_margin = -1. Violated constraint: joint_limit_margin >= 0"},
      {[](ServoConfig& c) { c.feature_tolerance = 0; }, "ServoConfig::feature_tolerance = 0. Violated constraint: feature_tolerance > 0"},
      {[](ServoConfig& c) { c.position_tolerance = 0; }, "ServoConfig::position_tolerance = 0. Violated constraint: position_tolerance > 0"},
      {[](ServoConfig& c) { c.rotation_tolerance = 0; }, "ServoConfig::rotation_tolerance = 0. Violated constraint: rotation_tolerance > 0"},
      {[](ServoConfig& c) { c.min_depth = 0; }, "ServoConfig::min_depth = 0. Violated constraint: min_depth > 0"},
  };
  for (const Case& k : cases) {
    ServoConfig c;
    k.break_it(c);
    try {
      validate(c);
      ADD_FAILURE() << "accepted: " << k.message;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(k.message));
    }
  }
}

TEST(ServoConfig, NonFiniteValuesAreRejected) {
  ServoConfig c;
  c.period = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = ServoConfig{};
  c.max_joint_velocity = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(ServoConfig, EnumLabels) {
  EXPECT_EQ(scheme_name(ServoScheme::kIbvs), "ibvs");
  EXPECT_EQ(scheme_name(ServoScheme::kPbvs), "pbvs");
  EXPECT_EQ(mounting_name(CameraMounting::kEyeToHand), "eye_to_hand");
  EXPECT_EQ(depth_name(InteractionDepth::kMean), "mean");
}

}  // namespace
}  // namespace vbc::control
