#pragma once
/// @file
/// PickPlaceSkill: the phase machine of a pick-and-place on top of VisualServo.
///
/// Inputs each tick: an observation (the target object's and the bin's tag as seen by the
/// wrist camera, the gripper state, the joint state and e_J_e, the flange pose b_M_e from the
/// arm's kinematics) and the phase to pursue, chosen outside: by the scripted expert now, by
/// the learned policy later. Output: joint velocities, the gripper opening to command and the
/// status of that phase.
///
/// What each phase does (heights of the gripper TCP above a tag, SkillConfig):
/// - approach, pre_grasp: IBVS/PBVS on the target's tag to approach_height, pre_grasp_height;
/// - descend: a straight TCP move along its approach axis down to grasp_height (shifted by
///   SkillTask::grasp_offset);
/// - grasp: hold still, close; done once the gripper holds;
/// - lift: straight up by lift_height (base frame z);
/// - transport: servo on the bin's tag to transport_height;
/// - place: straight down over the place point to SkillTask::place_height (default place_drop
///   below the transport height), from the
///   bin tag's pose last seen by the wrist camera (else the observation's estimate, else
///   straight down);
/// - release: hold still, open; done once the gripper no longer holds (release_frames);
/// - retreat: straight up by retreat_height.
/// In approach and transport, until the wrist camera first sees the tag in that phase, the skill
/// steers straight toward the goal computed from the tag's estimated pose (observation or its
/// own last sighting). Once the tag has been seen in a phase, losing it means holding still. Each phase has a timeout. Without its tag and
/// without an estimate (or with a malformed input) the skill holds still, braking at the
/// acceleration limit, and fails the phase after max_lost_frames.
/// A tick never throws.

#include <array>
#include <optional>
#include <string_view>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpMatrix.h>

#include "vbc/control/phase.hpp"
#include "vbc/control/skill_config.hpp"
#include "vbc/control/visual_servo.hpp"

namespace vbc::control {

/// A tag as the wrist camera sees it this frame.
struct TagView {
  bool visible = false;                   ///< detected, with corners and pose
  std::array<vpImagePoint, 4> corners_px; ///< ViSP order (see ServoInput::corners_px)
  vpHomogeneousMatrix c_M_t;              ///< pose of the tag in the camera frame
};

/// What the skill sees each tick.
struct SkillObservation {
  TagView target;  ///< the object's tag
  TagView bin;     ///< the destination bin's tag
  double gripper_opening = 0.0;  ///< [m] between the pads
  bool holding = false;          ///< the gripper holds an object
  vpColVector q, qdot;           ///< joint positions [rad] and velocities [rad/s], size n
  vpColVector q_min, q_max;      ///< joint limits [rad], size n (or both empty)
  vpMatrix e_J_e;                ///< 6 x n flange Jacobian, [v; w] in the flange frame
  vpHomogeneousMatrix b_M_e;     ///< flange pose in the arm base (base z up)
  /// Estimates of the tags' poses in the base frame from elsewhere (a scene camera), used to
  /// steer toward a tag the wrist camera does not see. The skill also remembers its own last
  /// sighting of each (the target's until it is grasped).
  std::optional<vpHomogeneousMatrix> b_M_target, b_M_bin;
};

/// How the pursued phase stands.
enum class SkillStatus {
  kRunning,    ///< working toward the phase's goal
  kPhaseDone,  ///< the phase's goal is reached (the caller may move on)
  kHolding,    ///< tag or input missing: holding still, counting frames
  kFailed,     ///< timed out or lost too long; holding still until another phase is asked
};

/// Why a phase failed.
enum class SkillFailure { kNone, kTimeout, kFeaturesLost, kInvalidInput, kInvalidTarget };

std::string_view status_name(SkillStatus status);
std::string_view failure_name(SkillFailure failure);

/// The output of one tick.
struct SkillCommand {
  Phase phase = Phase::kApproach;
  SkillStatus status = SkillStatus::kRunning;
  SkillFailure failure = SkillFailure::kNone;
  vpColVector qdot;        ///< joint velocities [rad/s]
  double gripper = 0.0;    ///< opening to command [m]
  double phase_time = 0.0; ///< time spent in this phase [s], this tick included
  int lost_frames = 0;     ///< consecutive frames without the tag / a valid input
  bool servoing = false;   ///< this tick ran the visual servo (`servo` is meaningful)
  ServoResult servo;       ///< the servo's result on servo phases
  double move_remaining = 0.0;  ///< [m] left on a straight move
};

/// The geometry of one pick-and-place, from the object's class and the bin (scenario data).
struct SkillTask {
  /// TCP height above the object's tag at grasp [m] (the tag is on the top face: minus half the
  /// object's height puts the pads around its middle). Must be below the pre-grasp height.
  double grasp_height = -0.02;
  /// Yaw of the TCP about the tag's z at approach, pre-grasp and grasp [rad]: 0 puts TCP x,
  /// the axis along which the pads close, along the tag's x (the servo may turn it by pi).
  /// Per class: across an elongated object's narrow side.
  double grasp_yaw = 0.0;
  /// Descend ends this far from above the tag's centre along the pads' length (TCP y), toward
  /// the wrist camera's side [m], so that the bulk of a long object held stays out of the
  /// camera's view (a pen held at its middle covers the bin tag in transport). 0: centred.
  /// Pre-grasp still centres the tag, which keeps it in view.
  double grasp_offset = 0.0;
  /// Pose, in the bin tag's frame, of the point above which the object is placed (the bin's
  /// centre at tag level, z along the tag's z). Identity: the tag itself.
  vpHomogeneousMatrix tag_M_place;
  /// TCP height above the bin tag's plane at release [m]; per class, e.g. the held object's
  /// centre height plus a small clearance so that it is set down rather than dropped. Unset:
  /// place_drop below the transport height.
  std::optional<double> place_height;
  /// Half sizes of the held object's bounding box along TCP x, y, z [m], centred on the
  /// object (grasp_offset from the TCP). Transport keeps the bin tag out of the part of the
  /// wrist image it covers. All zero (the default): not considered.
  std::array<double, 3> held_half_extents{0.0, 0.0, 0.0};
  /// No tag on the object's top for the wrist camera to servo on (an object lying on its side,
  /// app/loop/lying_object.hpp): approach and pre-grasp move straight to their goals from the
  /// observation's b_M_target, a virtual tag on its top, and end there; the target's wrist
  /// sightings are not used. Descend and the phases after it are as usual.
  bool blind = false;
};

/// The pick-and-place phase machine. Owns two VisualServo, hence neither copyable nor movable.
class PickPlaceSkill {
 public:
  /// @param config validated here (throws std::invalid_argument)
  /// @param cam wrist camera intrinsics
  /// @param e_M_c wrist camera pose in the flange frame
  /// @param e_M_g gripper TCP pose in the flange frame (z = approach axis, the pads
  ///        close along x)
  PickPlaceSkill(const SkillConfig& config, const vpCameraParameters& cam,
                 const vpHomogeneousMatrix& e_M_c, const vpHomogeneousMatrix& e_M_g);
  PickPlaceSkill(const PickPlaceSkill&) = delete;
  PickPlaceSkill& operator=(const PickPlaceSkill&) = delete;

  /// One period pursuing `phase`. Asking for a phase other than the last one enters it anew
  /// (timer, lost-frame count, servo target, straight-move goal), with no velocity jump.
  SkillCommand tick(const SkillObservation& observation, Phase phase) noexcept;

  /// Forgets the current phase: the next tick enters its phase anew.
  void reset() noexcept;
  /// The joint speeds in force now, when another controller (a homing move) sent the last
  /// command: the next tick's acceleration limit starts from them, not from the skill's own
  /// last command. Ignored when not finite.
  void continue_from(const vpColVector& qdot) noexcept;

  /// Sets the geometry of the next pick-and-place (and forgets the current phase and the
  /// remembered tag sightings). Initially: grasp_height from the config, place at the bin tag.
  /// @throws std::invalid_argument for a non-finite or non-rigid tag_M_place or a grasp
  /// height not below the pre-grasp height.
  void set_task(const SkillTask& task);
  const SkillTask& task() const { return task_; }

  /// The desired tag pose in the camera frame that puts the TCP `tcp_height` above the point
  /// t_M_p of the tag (default its centre), approach axis into the tag, TCP x along the tag's
  /// x turned by `yaw` [rad] about the tag's z.
  vpHomogeneousMatrix desired_tag_pose(double tcp_height,
                                       const vpHomogeneousMatrix& t_M_p = vpHomogeneousMatrix(),
                                       double yaw = 0.0) const;

  /// The yaw of the place pose for transport. The object's yaw in the bin is free, but the
  /// wrist camera is off the approach axis: with the place point beside the tag a bad yaw puts
  /// the tag out of view. Candidates are those whose bin-tag corners fall within
  /// transport_view_slack of the best distance from the image border (the image taken as
  /// 2 u0 x 2 v0), and, with the tag's white border, clear of the held object's image
  /// (SkillTask::held_half_extents). Given an observation with the bin tag's pose (its estimate or the skill's
  /// last sighting) and the arm state, the candidate that turns the TCP least about its
  /// approach axis wins, rejecting those that would take the last joint (taken to turn the
  /// tool about that axis) within transport_joint_margin of its limits; otherwise the best view.
  double transport_yaw(const SkillObservation* obs = nullptr) const;

  const SkillConfig& config() const { return config_; }
  /// The servo on the object tags, and the one on the bin tags.
  const VisualServo& servo() const { return servo_; }
  const VisualServo& bin_servo() const { return bin_servo_; }

 private:
  void enter(Phase phase, const SkillObservation& obs);
  SkillCommand tick_impl(const SkillObservation& obs, Phase phase);
  void servo_phase(const SkillObservation& obs, VisualServo& servo, const TagView& tag,
                   SkillCommand& out);
  static ServoConfig object_servo_config(const SkillConfig& config);
  static ServoConfig bin_servo_config(const SkillConfig& config);
  void move_phase(const SkillObservation& obs, SkillCommand& out);
  bool valid_arm_input(const SkillObservation& obs) const;
  /// Straight TCP move toward b_M_g_goal_ (position and orientation); false if the input is
  /// malformed (then it holds).
  bool straight_move(const SkillObservation& obs, SkillCommand& out);
  void remember(const SkillObservation& obs);
  /// A pixel rectangle of the wrist image.
  struct ImageBox {
    double u_lo, u_hi, v_lo, v_hi;
  };
  /// Where the held object (SkillTask::held_half_extents) shows in the wrist image, if given.
  std::optional<ImageBox> held_object_image_box() const;
  /// The transport servo's point in the bin tag's frame: transport_fraction of the way to the
  /// place point.
  vpHomogeneousMatrix transport_point() const;
  void hold(SkillCommand& out, const SkillObservation& obs);
  void lost(SkillCommand& out, SkillFailure failure);
  double gripper_for(Phase phase) const;

  SkillConfig config_;
  SkillTask task_;
  vpHomogeneousMatrix e_M_c_;
  vpHomogeneousMatrix e_M_g_;
  vpHomogeneousMatrix g_M_c_;
  VisualServo servo_;      // on the object's tag
  VisualServo bin_servo_;  // on the bin's tag (its own tag size)

  std::optional<Phase> phase_;
  int ticks_ = 0;
  int lost_frames_ = 0;
  int release_ticks_ = 0;
  bool done_ = false;
  bool failed_ = false;
  SkillFailure failure_ = SkillFailure::kNone;
  bool move_started_ = false;
  bool last_tick_servo_ = false;
  bool seen_in_phase_ = false;
  vpHomogeneousMatrix b_M_g_goal_;
  double transport_yaw_ = 0.0;
  std::optional<vpHomogeneousMatrix> b_M_target_seen_, b_M_bin_seen_;
  vpColVector qdot_prev_;
};

}  // namespace vbc::control
