#include "vbc/control/skill_config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vbc::control {
namespace {

void require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (ok && std::isfinite(value)) return;
  std::ostringstream msg;
  msg << "SkillConfig::" << field << " = " << value << ". Violated constraint: " << rule;
  throw std::invalid_argument(msg.str());
}

}  // namespace

void validate(const SkillConfig& c) {
  validate(c.servo);
  require(c.bin_tag_size >= 0, "bin_tag_size", c.bin_tag_size, "bin_tag_size >= 0");
  require(c.approach_gain_scale > 0, "approach_gain_scale", c.approach_gain_scale,
          "approach_gain_scale > 0");
  require(std::isfinite(c.approach_height), "approach_height", c.approach_height, "finite");
  require(c.pre_grasp_height < c.approach_height, "pre_grasp_height", c.pre_grasp_height,
          "pre_grasp_height < approach_height");
  require(c.grasp_height < c.pre_grasp_height, "grasp_height", c.grasp_height,
          "grasp_height < pre_grasp_height");
  require(std::isfinite(c.transport_height), "transport_height", c.transport_height, "finite");
  require(c.transport_fraction >= 0 && c.transport_fraction <= 1, "transport_fraction",
          c.transport_fraction, "0 <= transport_fraction <= 1");
  require(c.transport_view_slack >= 0, "transport_view_slack", c.transport_view_slack,
          "transport_view_slack >= 0");
  require(c.transport_joint_margin >= 0, "transport_joint_margin", c.transport_joint_margin,
          "transport_joint_margin >= 0");
  require(c.place_drop >= 0, "place_drop", c.place_drop, "place_drop >= 0");
  require(c.lift_height >= 0, "lift_height", c.lift_height, "lift_height >= 0");
  require(c.retreat_height >= 0, "retreat_height", c.retreat_height, "retreat_height >= 0");
  require(c.approach_position_tolerance > 0, "approach_position_tolerance",
          c.approach_position_tolerance, "approach_position_tolerance > 0");
  require(c.approach_rotation_tolerance > 0, "approach_rotation_tolerance",
          c.approach_rotation_tolerance, "approach_rotation_tolerance > 0");
  require(c.position_tolerance > 0, "position_tolerance", c.position_tolerance,
          "position_tolerance > 0");
  require(c.rotation_tolerance > 0, "rotation_tolerance", c.rotation_tolerance,
          "rotation_tolerance > 0");
  require(c.move_speed > 0, "move_speed", c.move_speed, "move_speed > 0");
  require(c.move_gain > 0, "move_gain", c.move_gain, "move_gain > 0");
  require(c.move_tolerance > 0, "move_tolerance", c.move_tolerance, "move_tolerance > 0");
  require(c.gripper_open > c.gripper_closed, "gripper_open", c.gripper_open,
          "gripper_open > gripper_closed");
  require(c.gripper_closed >= 0, "gripper_closed", c.gripper_closed, "gripper_closed >= 0");
  require(c.release_frames >= 0, "release_frames", c.release_frames, "release_frames >= 0");
  require(c.max_lost_frames >= 1, "max_lost_frames", c.max_lost_frames, "max_lost_frames >= 1");
  for (std::size_t i = 0; i < kPhaseCount; ++i) {
    const std::string field = "phase_timeout[" + std::string(kPhaseNames[i]) + "]";
    require(c.phase_timeout[i] > 0, field, c.phase_timeout[i], field + " > 0");
  }
}

}  // namespace vbc::control
