#pragma once
/// @file
/// The configuration of VisualServo: the servo scheme, the gain, the command limits and the
/// convergence thresholds. Every field has a documented default; validate() names the field,
/// its value and the rule it breaks.

#include <string_view>

namespace vbc::control {

/// Which visual features the servo regulates.
enum class ServoScheme {
  kIbvs,  ///< image-based: the 4 corners of a tag as points (x, y) with depth Z
  kPbvs,  ///< position-based: translation cd_t_c plus theta-u of cd_R_c (from the tag pose)
};

/// Where the camera is.
enum class CameraMounting {
  kEyeInHand,  ///< camera on the flange (constant e_M_c); vpServo::EYEINHAND_L_cVe_eJe
  kEyeToHand,  ///< fixed camera watching a tag on the flange (c_M_e each tick);
               ///< vpServo::EYETOHAND_L_cVe_eJe
};

/// The depth used in the IBVS interaction matrix (ViSP's vpServo interaction matrix types).
enum class InteractionDepth {
  kCurrent,  ///< L(s, Z) at the current features and depths
  kDesired,  ///< L(s*, Z*) at the desired features and depths
  kMean,     ///< (L(s, Z) + L(s*, Z*)) / 2
};

/// The label of a scheme, mounting or depth, e.g. "ibvs", "eye_in_hand", "mean".
std::string_view scheme_name(ServoScheme scheme);
std::string_view mounting_name(CameraMounting mounting);
std::string_view depth_name(InteractionDepth depth);

/// Configuration of VisualServo. Units SI; angles in rad.
struct ServoConfig {
  ServoScheme scheme = ServoScheme::kIbvs;
  CameraMounting mounting = CameraMounting::kEyeInHand;
  InteractionDepth depth = InteractionDepth::kCurrent;

  /// Edge of the tag's black square [m]; the 3-D corners are (+-s/2, +-s/2, 0) in the tag
  /// frame, in ViSP's corner order (bottom-left, bottom-right, top-right, top-left).
  double tag_size = 0.05;

  /// Adaptive gain lambda(x) = a exp(-b x) + c with x = |J+ e|_inf (vpAdaptiveGain):
  /// lambda(0) = gain_at_zero, lambda(inf) = gain_at_infinity, lambda'(0) = gain_slope_at_zero.
  /// gain_at_zero == gain_at_infinity gives a constant gain.
  double gain_at_zero = 3.0;
  double gain_at_infinity = 1.0;
  double gain_slope_at_zero = 30.0;

  /// Continuous start: computeControlLaw(t, qdot_0) so that the command starts at the velocity
  /// the arm had when the task started and blends into the servo law as exp(-mu t).
  bool continuous_start = true;
  double mu = 4.0;  ///< [1/s] decay rate of the start term (ViSP's default)

  /// Control period [s]: advances the servo clock and scales the acceleration limit.
  double period = 0.04;

  /// Per-joint speed limit [rad/s]; the whole command is scaled down so that no joint exceeds
  /// it (the direction is kept).
  double max_joint_velocity = 1.0;
  /// Per-joint acceleration limit [rad/s^2]: the change of the command in one period is
  /// scaled down to max_joint_acceleration * period.
  double max_joint_acceleration = 4.0;

  /// Damped least squares: when the smallest singular value of the arm part A = c_V_e e_J_e
  /// drops below singular_threshold, A's inverse becomes A^T (A A^T + d^2 I)^-1 with
  /// d^2 = (1 - (sigma_min / singular_threshold)^2) max_damping^2 (continuous at the threshold).
  double singular_threshold = 0.05;
  double max_damping = 0.05;

  /// Joint-limit avoidance, vpServo::secondaryTaskJointLimitAvoidance(rho, rho1, lambda_tune):
  /// active in the outer rho fraction of each joint range.
  double joint_limit_rho = 0.1;
  double joint_limit_rho1 = 0.3;
  double joint_limit_lambda_tune = 0.7;
  /// Hard clamp: a joint is never commanded closer than this to a limit [rad], and its speed
  /// toward the limit allows stopping there at max_joint_acceleration.
  double joint_limit_margin = 0.01;

  /// Among the desired frame cd_M_t and cd_M_t * Rz(pi) use the one closer (smaller rotation)
  /// to the current pose, chosen when a target is set and kept for that target.
  bool choose_closest_desired = true;

  /// Convergence needs all three: sum of squared feature errors (normalised image coordinates
  /// for IBVS, m^2 + rad^2 for PBVS) below feature_tolerance, and the pose error between the
  /// current and the desired tag pose below position_tolerance [m] and rotation_tolerance
  /// [rad]. (A feature threshold alone of 1e-4 still leaves about 1 cm.)
  double feature_tolerance = 1e-7;
  double position_tolerance = 0.001;
  double rotation_tolerance = 0.5 * 3.14159265358979323846 / 180.0;

  /// A desired or measured corner closer to the image plane than this is rejected [m].
  double min_depth = 0.01;
};

/// Throws std::invalid_argument naming the first field that breaks its constraint, e.g.
/// "ServoConfig::period = 0. Violated constraint: period > 0".
void validate(const ServoConfig& config);

}  // namespace vbc::control
