#include "vbc/control/servo_config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vbc::control {
namespace {

// Ceres-style: "ServoConfig::<field> = <value>. Violated constraint: <rule>".
void require(bool ok, const char* field, double value, const char* rule) {
  if (ok && std::isfinite(value)) return;
  std::ostringstream msg;
  msg << "ServoConfig::" << field << " = " << value << ". Violated constraint: " << rule;
  throw std::invalid_argument(msg.str());
}

}  // namespace

std::string_view scheme_name(ServoScheme scheme) {
  return scheme == ServoScheme::kIbvs ? "ibvs" : "pbvs";
}

std::string_view mounting_name(CameraMounting mounting) {
  return mounting == CameraMounting::kEyeInHand ? "eye_in_hand" : "eye_to_hand";
}

std::string_view depth_name(InteractionDepth depth) {
  switch (depth) {
    case InteractionDepth::kCurrent: return "current";
    case InteractionDepth::kDesired: return "desired";
    case InteractionDepth::kMean: return "mean";
  }
  return "unknown";
}

void validate(const ServoConfig& c) {
  require(c.tag_size > 0, "tag_size", c.tag_size, "tag_size > 0");
  require(c.gain_at_infinity > 0, "gain_at_infinity", c.gain_at_infinity,
          "gain_at_infinity > 0");
  require(c.gain_at_zero >= c.gain_at_infinity, "gain_at_zero", c.gain_at_zero,
          "gain_at_zero >= gain_at_infinity");
  require(c.gain_slope_at_zero >= 0, "gain_slope_at_zero", c.gain_slope_at_zero,
          "gain_slope_at_zero >= 0");
  require(c.mu > 0, "mu", c.mu, "mu > 0");
  require(c.period > 0, "period", c.period, "period > 0");
  require(c.max_joint_velocity > 0, "max_joint_velocity", c.max_joint_velocity,
          "max_joint_velocity > 0");
  require(c.max_joint_acceleration > 0, "max_joint_acceleration", c.max_joint_acceleration,
          "max_joint_acceleration > 0");
  require(c.singular_threshold >= 0, "singular_threshold", c.singular_threshold,
          "singular_threshold >= 0");
  require(c.max_damping >= 0, "max_damping", c.max_damping, "max_damping >= 0");
  require(c.joint_limit_rho > 0 && c.joint_limit_rho <= 0.5, "joint_limit_rho",
          c.joint_limit_rho, "0 < joint_limit_rho <= 0.5");
  require(c.joint_limit_rho1 > 0 && c.joint_limit_rho1 <= 1, "joint_limit_rho1",
          c.joint_limit_rho1, "0 < joint_limit_rho1 <= 1");
  require(c.joint_limit_lambda_tune >= 0 && c.joint_limit_lambda_tune <= 1,
          "joint_limit_lambda_tune", c.joint_limit_lambda_tune,
          "0 <= joint_limit_lambda_tune <= 1");
  require(c.joint_limit_margin >= 0, "joint_limit_margin", c.joint_limit_margin,
          "joint_limit_margin >= 0");
  require(c.feature_tolerance > 0, "feature_tolerance", c.feature_tolerance,
          "feature_tolerance > 0");
  require(c.position_tolerance > 0, "position_tolerance", c.position_tolerance,
          "position_tolerance > 0");
  require(c.rotation_tolerance > 0, "rotation_tolerance", c.rotation_tolerance,
          "rotation_tolerance > 0");
  require(c.min_depth > 0, "min_depth", c.min_depth, "min_depth > 0");
}

}  // namespace vbc::control
