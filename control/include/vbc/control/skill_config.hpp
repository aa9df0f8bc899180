#pragma once
/// @file
/// The configuration of the control component: the servo (ServoConfig) and the pick-and-place
/// skill on top of it. Heights are of the gripper's TCP above a tag, along the tag's z (out
/// of the tag face); the gripper's approach axis (TCP z) points into the tag.

#include <array>

#include "vbc/control/phase.hpp"
#include "vbc/control/servo_config.hpp"

namespace vbc::control {

/// ServoConfig's defaults but for the IBVS interaction matrix: the mean of L(s, Z) and L(s*, Z*).
inline ServoConfig mean_interaction_servo() {
  ServoConfig c;
  c.depth = InteractionDepth::kMean;
  return c;
}

/// Configuration of PickPlaceSkill (and of the VisualServo it drives). Units SI.
struct SkillConfig {
  /// Scheme, gains, limits; servo.period is the skill's tick too; servo.tag_size is the object
  /// tags' size. The IBVS interaction matrix is the mean of the current and the desired one
  /// (InteractionDepth::kMean): with the current one alone, an approach from the side stopped
  /// in a local minimum of the four corners' IBVS (Chaumette 1998), the features matched to
  /// 1e-5 with the gripper 21 degrees off the vertical, and timed out (sort3 seed 7502,
  /// BENCHMARKS.md "faults in the closed loop").
  ServoConfig servo = mean_interaction_servo();
  /// Edge of the bin tags' black square [m]; 0 = the same as servo.tag_size.
  double bin_tag_size = 0.0;
  /// The servo on the object's tag (approach, pre-grasp) runs at servo's gains times this;
  /// transport's servo on the bin tag and the straight moves keep theirs. Nothing is held
  /// while it runs, so it may be faster than the phases that carry the object.
  double approach_gain_scale = 1.0;

  /// TCP height above the object's tag at the end of approach, pre-grasp and grasp [m]. The
  /// grasp height is usually negative: the tag is on top of the object, the pads close
  /// around its middle; it is the default of SkillTask::grasp_height (per object class).
  double approach_height = 0.20;
  double pre_grasp_height = 0.10;
  double grasp_height = -0.02;
  /// TCP height above the bin's tag at the end of transport [m].
  double transport_height = 0.15;
  /// Transport ends above this fraction of the way from the bin's tag to the place point
  /// (SkillTask::tag_M_place), so that the tag stays well in the wrist camera's view; place
  /// then moves straight to the place point, place_drop lower, from the tag pose last seen.
  double transport_fraction = 0.5;
  /// Transport yaw (PickPlaceSkill::transport_yaw): the view score a yaw may lose against the
  /// best (a fraction of the half image), and how close to its limits the last joint may end.
  double transport_view_slack = 0.15;
  double transport_joint_margin = 0.5;  ///< [rad]
  /// Vertical travel of the place, lift and retreat moves [m] (down, up, up in the base frame).
  double place_drop = 0.05;
  double lift_height = 0.10;
  double retreat_height = 0.10;

  /// Phase completion: approach within a coarse pose tolerance, the other servo phases within
  /// position_tolerance / rotation_tolerance of their goal.
  double approach_position_tolerance = 0.03;                ///< [m]
  double approach_rotation_tolerance = 5 * 3.14159265358979323846 / 180.0;  ///< [rad]
  double position_tolerance = 0.002;                         ///< [m]
  double rotation_tolerance = 1 * 3.14159265358979323846 / 180.0;  ///< [rad]

  /// Straight moves (descend, lift, place, retreat): TCP speed [m/s], the proportional gain
  /// that slows it near the end [1/s], and the distance at which a move is done [m].
  double move_speed = 0.3;
  double move_gain = 4.0;
  double move_tolerance = 0.002;

  /// Gripper openings commanded [m]: open for approach to descend and from release on.
  double gripper_open = 0.08;
  double gripper_closed = 0.0;
  /// Release is done once the gripper no longer holds and this many frames have passed.
  int release_frames = 5;

  /// Frames the skill holds still with the tag (or a valid input) missing before it fails the
  /// phase.
  int max_lost_frames = 10;

  /// Time limit of each phase [s], indexed by Phase.
  std::array<double, kPhaseCount> phase_timeout = {15.0, 10.0, 5.0, 2.0, 4.0,
                                                   20.0, 4.0, 2.0, 4.0};
};

/// Throws std::invalid_argument naming the first field that breaks its constraint (the servo's
/// fields as "ServoConfig::...", the skill's as "SkillConfig::...").
void validate(const SkillConfig& config);

}  // namespace vbc::control
