#pragma once
/// @file
/// VisualServo: ViSP's vpServo on one AprilTag, IBVS on its four corners or PBVS on its pose,
/// eye-in-hand or eye-to-hand, producing joint velocities through c_V_e and the arm Jacobian
/// e_J_e it is given (vpServo::EYEINHAND_L_cVe_eJe / EYETOHAND_L_cVe_eJe).
///
/// Inputs each tick (ServoInput): the tag's corners [px] and pose c_M_t from perception, the
/// arm's e_J_e (6 x n, rows [v; w] in the flange frame), optionally the joint positions and
/// limits, and for eye-to-hand the flange pose c_M_e. Output (ServoResult): joint velocities
/// qdot [rad/s] and a status. The target is the desired tag pose in the camera frame, cd_M_t.
///
/// Per tick: vpServo's law with vpAdaptiveGain and the continuous start; damped least squares
/// when the task Jacobian is near singular; joint-limit avoidance as a secondary task
/// (vpServo::secondaryTaskJointLimitAvoidance) plus a hard clamp; speed then acceleration
/// limits. A tick never throws: anything it cannot servo on gives a stop status and a braking
/// command. Inputs must also be of sane magnitude (corners within 1e5 px, translations within
/// 1e3 m, e_J_e entries and joint values within 1e3): beyond that they count as malformed.

#include <array>
#include <string_view>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpPoint.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/visual_features/vpFeatureThetaU.h>
#include <visp3/visual_features/vpFeatureTranslation.h>
#include <visp3/vs/vpAdaptiveGain.h>
#include <visp3/vs/vpServo.h>

#include "vbc/control/servo_config.hpp"

namespace vbc::control {

/// What a tick did. Only kRunning and kConverged carry a servo command; every other status
/// comes with the safe stop (the previous command braked at the acceleration limit).
enum class ServoStatus {
  kRunning,             ///< servoing toward the target
  kConverged,           ///< feature error and pose error within tolerance (still regulating)
  kFeaturesLost,        ///< a corner (IBVS) or the tag pose is not visible
  kInvalidMeasurement,  ///< a non-finite corner or pose, or a tag corner behind the camera
  kInvalidJacobian,     ///< e_J_e not 6 x n or not finite; q, q_min, q_max, qdot not of size n;
                        ///< eye-to-hand c_M_e not a finite pose
  kNoTarget,            ///< no target set yet
  kInvalidTarget,       ///< the target was rejected (not finite, or a corner behind the camera)
  kInternalError,       ///< ViSP threw or produced a non-finite command
};

/// The label of a status, e.g. "features_lost".
std::string_view status_name(ServoStatus status);

/// True for kRunning and kConverged.
inline bool is_servoing(ServoStatus s) {
  return s == ServoStatus::kRunning || s == ServoStatus::kConverged;
}

/// The measurements of one tick.
struct ServoInput {
  /// Tag corners [px], in the order of tag_corners(): bottom-left, bottom-right, top-right,
  /// top-left of the printed tag (vpDetectorAprilTag::getPolygon order). IBVS only.
  std::array<vpImagePoint, 4> corners_px;
  /// Which corners are measured (IBVS needs all four).
  std::array<bool, 4> corner_visible = {true, true, true, true};
  /// Whether c_M_t is measured (needed by both schemes: depth for IBVS, features for PBVS).
  bool pose_visible = true;
  /// Pose of the tag in the camera frame.
  vpHomogeneousMatrix c_M_t;
  /// Eye-to-hand only: pose of the flange in the (fixed) camera frame.
  vpHomogeneousMatrix c_M_e;
  /// Arm Jacobian, 6 x n, flange twist [v; w] in the flange frame = e_J_e * qdot. A free-flying
  /// camera is the 6 x 6 identity with e_M_c = I.
  vpMatrix e_J_e;
  /// Joint positions, lower and upper limits [rad]: all three of size n, or all empty (no
  /// joint-limit handling).
  vpColVector q, q_min, q_max;
  /// Measured joint velocities, size n, for the joint-limit avoidance gate; empty: the last
  /// command is used.
  vpColVector qdot;
  /// False while the arm is not yet released: the servo clock stays at t = 0 so the command is
  /// the start velocity (vpServo refreshes its initial error at t == 0).
  bool released = true;
};

/// The command and diagnostics of one tick.
struct ServoResult {
  ServoStatus status = ServoStatus::kNoTarget;
  vpColVector qdot;  ///< joint velocities [rad/s], size n (on a stop: the previous size)
  vpColVector v_c;   ///< the camera twist c_V_e e_J_e qdot it gives, [v; w] in c (6, or empty)
  double feature_error = 0.0;   ///< sum of squared feature errors (vpServo::getError)
  double position_error = 0.0;  ///< [m] eye-in-hand: |cd_t_c|; eye-to-hand: |c_t_t - cd_t_t|
  double rotation_error = 0.0;  ///< [rad] angle between current and desired orientation
  double gain = 0.0;            ///< lambda used this tick
  double min_singular_value = 0.0;  ///< of the arm part c_V_e e_J_e (6 x n)
  bool damped = false;              ///< damped least squares was active (arm near singular)
  bool velocity_saturated = false;
  bool acceleration_limited = false;
  bool joint_limited = false;       ///< the avoidance task acted or a joint was clamped
};

/// Visual servo on one tag over vpServo. Owns its features (vpServo keeps raw pointers to
/// them), so it is neither copyable nor movable.
class VisualServo {
 public:
  /// @param config validated here (throws std::invalid_argument)
  /// @param cam intrinsics of the camera whose pixels come in ServoInput::corners_px
  /// @param e_M_c eye-in-hand: pose of the camera in the flange frame (ignored eye-to-hand)
  VisualServo(const ServoConfig& config, const vpCameraParameters& cam,
              const vpHomogeneousMatrix& e_M_c = vpHomogeneousMatrix());
  ~VisualServo();
  VisualServo(const VisualServo&) = delete;
  VisualServo& operator=(const VisualServo&) = delete;
  VisualServo(VisualServo&&) = delete;
  VisualServo& operator=(VisualServo&&) = delete;

  /// Sets the desired tag pose in the camera frame and restarts the servo clock, so the
  /// command continues from the current one (no jump when the task switches). Returns
  /// kInvalidTarget (and drops the target) when cd_M_t is not finite or a corner lies behind
  /// the camera, else kRunning. The pi-about-z choice is made on the next tick that sees the
  /// tag. Never throws.
  ServoStatus set_target(const vpHomogeneousMatrix& cd_M_t) noexcept;

  /// Tells the servo the arm's actual joint velocities (e.g. zero at rest, or after an
  /// external stop): the reference for the acceleration limit and the continuous start.
  /// Also restarts the servo clock.
  void reset(const vpColVector& qdot) noexcept;

  /// One control period: the command for the measurements in `input`. Never throws.
  ServoResult tick(const ServoInput& input) noexcept;

  /// The desired tag pose in use (after the pi-about-z choice).
  const vpHomogeneousMatrix& desired_pose() const { return cd_M_t_used_; }
  /// Whether the desired pose in use is the target turned by pi about z.
  bool desired_turned() const { return turned_; }
  /// The interaction matrix of the last servoing tick (8 x 6 IBVS, 6 x 6 PBVS).
  vpMatrix interaction_matrix() const { return task_.getInteractionMatrix(); }
  /// Servo clock [s] since the target was set (0 while not released).
  double time() const { return t_; }
  const ServoConfig& config() const { return config_; }
  const vpCameraParameters& camera() const { return cam_; }

 private:
  ServoResult tick_impl(const ServoInput& input);
  ServoResult stop(ServoStatus status, unsigned int n);
  void update_features(const ServoInput& input);
  bool depths_valid(const vpHomogeneousMatrix& c_M_t) const;

  ServoConfig config_;
  vpCameraParameters cam_;
  vpHomogeneousMatrix c_M_e_in_hand_;
  std::array<vpPoint, 4> corners_t_;

  // vpServo keeps pointers to these: members of a non-movable object, never reallocated.
  std::array<vpFeaturePoint, 4> s_point_;
  std::array<vpFeaturePoint, 4> s_point_star_;
  vpFeatureTranslation s_t_{vpFeatureTranslation::cdMc};
  vpFeatureTranslation s_t_star_{vpFeatureTranslation::cdMc};
  vpFeatureThetaU s_tu_{vpFeatureThetaU::cdRc};
  vpFeatureThetaU s_tu_star_{vpFeatureThetaU::cdRc};
  vpServo task_;
  vpAdaptiveGain lambda_;

  bool has_target_ = false;
  bool target_rejected_ = false;
  bool choice_pending_ = false;
  bool turned_ = false;
  vpHomogeneousMatrix cd_M_t_;
  vpHomogeneousMatrix cd_M_t_used_;

  double t_ = 0.0;              // servo clock since the start of the task
  bool restart_ = true;         // the next servoing tick is t = 0
  vpColVector qdot_start_;      // command when the task (re)started: the continuous-start term
  vpColVector e1_initial_;      // J+ e at t = 0, as vpServo keeps it (for the damped law)
  vpColVector qdot_prev_;       // last command
};

}  // namespace vbc::control
