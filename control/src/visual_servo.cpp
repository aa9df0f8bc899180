#include "vbc/control/visual_servo.hpp"

#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/core/vpVelocityTwistMatrix.h>

#include "vbc/control/command_limits.hpp"
#include "vbc/control/damped_inverse.hpp"
#include "vbc/control/desired_pose.hpp"

namespace vbc::control {
namespace {

bool finite(const vpArray2D<double>& a) {
  for (unsigned int i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a.data[i])) return false;
  }
  return true;
}

// Inputs beyond these magnitudes are rejected as malformed: they are far outside any real
// cell, and ViSP's SVD (GSL) aborts the process on an overflowing task Jacobian instead of
// throwing, so nothing that could overflow may reach vpServo.
constexpr double kMaxPixel = 1e5;        // [px]
constexpr double kMaxTranslation = 1e3;  // [m]
constexpr double kMaxJacobian = 1e3;     // entries of e_J_e
constexpr double kMaxJoint = 1e3;        // [rad], [rad/s]

bool bounded(const vpArray2D<double>& a, double bound) {
  for (unsigned int i = 0; i < a.size(); ++i) {
    if (!(std::fabs(a.data[i]) <= bound)) return false;  // false for NaN too
  }
  return true;
}

bool finite_pose(const vpHomogeneousMatrix& M) {
  return bounded(M, kMaxTranslation) && M.isAnHomogeneousMatrix(1e-6);
}

vpServo::vpServoIteractionMatrixType visp_depth(InteractionDepth d) {
  switch (d) {
    case InteractionDepth::kCurrent: return vpServo::CURRENT;
    case InteractionDepth::kDesired: return vpServo::DESIRED;
    case InteractionDepth::kMean: return vpServo::MEAN;
  }
  return vpServo::CURRENT;
}

// Depth of a tag-frame point in the camera frame c, given c_M_t.
double depth_in(const vpHomogeneousMatrix& c_M_t, const vpPoint& p) {
  return c_M_t[2][0] * p.get_oX() + c_M_t[2][1] * p.get_oY() + c_M_t[2][2] * p.get_oZ() +
         c_M_t[2][3];
}

}  // namespace

std::string_view status_name(ServoStatus status) {
  switch (status) {
    case ServoStatus::kRunning: return "running";
    case ServoStatus::kConverged: return "converged";
    case ServoStatus::kFeaturesLost: return "features_lost";
    case ServoStatus::kInvalidMeasurement: return "invalid_measurement";
    case ServoStatus::kInvalidJacobian: return "invalid_jacobian";
    case ServoStatus::kNoTarget: return "no_target";
    case ServoStatus::kInvalidTarget: return "invalid_target";
    case ServoStatus::kInternalError: return "internal_error";
  }
  return "unknown";
}

VisualServo::VisualServo(const ServoConfig& config, const vpCameraParameters& cam,
                         const vpHomogeneousMatrix& e_M_c)
    : config_(config), cam_(cam), corners_t_(tag_corners(config.tag_size)) {
  validate(config_);
  if (!(cam.get_px() > 0) || !(cam.get_py() > 0) || !std::isfinite(cam.get_u0()) ||
      !std::isfinite(cam.get_v0())) {
    std::ostringstream msg;
    msg << "VisualServo: camera px = " << cam.get_px() << ", py = " << cam.get_py()
        << ". Violated constraint: px > 0, py > 0, finite principal point";
    throw std::invalid_argument(msg.str());
  }
  if (!finite_pose(e_M_c)) {
    throw std::invalid_argument("VisualServo: e_M_c is not a finite rigid transformation");
  }
  c_M_e_in_hand_ = e_M_c.inverse();

  task_.setServo(config_.mounting == CameraMounting::kEyeInHand ? vpServo::EYEINHAND_L_cVe_eJe
                                                                 : vpServo::EYETOHAND_L_cVe_eJe);
  task_.setInteractionMatrixType(visp_depth(config_.depth), vpServo::PSEUDO_INVERSE);
  // The desired features change with each target: never reuse a stale L(s*).
  task_.setForceInteractionMatrixComputation(true);
  lambda_.initStandard(config_.gain_at_zero, config_.gain_at_infinity,
                       config_.gain_slope_at_zero);
  task_.setLambda(lambda_);
  task_.setMu(config_.mu);
  if (config_.scheme == ServoScheme::kIbvs) {
    for (std::size_t i = 0; i < 4; ++i) task_.addFeature(s_point_[i], s_point_star_[i]);
  } else {
    task_.addFeature(s_t_, s_t_star_);
    task_.addFeature(s_tu_, s_tu_star_);
  }
}

VisualServo::~VisualServo() = default;

bool VisualServo::depths_valid(const vpHomogeneousMatrix& c_M_t) const {
  for (const vpPoint& p : corners_t_) {
    if (!(depth_in(c_M_t, p) >= config_.min_depth)) return false;
  }
  return true;
}

ServoStatus VisualServo::set_target(const vpHomogeneousMatrix& cd_M_t) noexcept {
  restart_ = true;
  if (!finite_pose(cd_M_t) || !depths_valid(cd_M_t)) {
    has_target_ = false;
    target_rejected_ = true;
    return ServoStatus::kInvalidTarget;
  }
  cd_M_t_ = cd_M_t;
  cd_M_t_used_ = cd_M_t;
  turned_ = false;
  has_target_ = true;
  target_rejected_ = false;
  choice_pending_ = true;
  return ServoStatus::kRunning;
}

void VisualServo::reset(const vpColVector& qdot) noexcept {
  qdot_prev_ = finite(qdot) ? qdot : vpColVector(qdot.size(), 0.0);
  restart_ = true;
}

ServoResult VisualServo::stop(ServoStatus status, unsigned int n) {
  ServoResult r;
  r.status = status;
  if (qdot_prev_.size() == 0) qdot_prev_.resize(n <= 64 ? n : 0, true);
  r.qdot = braking_command(qdot_prev_, config_.max_joint_acceleration, config_.period);
  qdot_prev_ = r.qdot;
  restart_ = true;  // resume with a continuous start from the braking velocity
  return r;
}

void VisualServo::update_features(const ServoInput& in) {
  if (config_.scheme == ServoScheme::kIbvs) {
    for (std::size_t i = 0; i < 4; ++i) {
      double x = 0, y = 0;
      vpPixelMeterConversion::convertPoint(cam_, in.corners_px[i], x, y);
      s_point_[i].buildFrom(x, y, depth_in(in.c_M_t, corners_t_[i]));
    }
  } else {
    const vpHomogeneousMatrix cd_M_c = cd_M_t_used_ * in.c_M_t.inverse();
    s_t_.buildFrom(cd_M_c);
    s_tu_.buildFrom(cd_M_c);
  }
}

ServoResult VisualServo::tick(const ServoInput& input) noexcept {
  try {
    return tick_impl(input);
  } catch (...) {
    try {
      return stop(ServoStatus::kInternalError, input.e_J_e.getCols());
    } catch (...) {
      ServoResult r;
      r.status = ServoStatus::kInternalError;
      return r;
    }
  }
}

ServoResult VisualServo::tick_impl(const ServoInput& in) {
  const unsigned int n = in.e_J_e.getCols();
  // Inputs that are not measurements of the scene: the arm's Jacobian and joint state.
  if (in.e_J_e.getRows() != 6 || n == 0 || n > 64 || !bounded(in.e_J_e, kMaxJacobian)) {
    return stop(ServoStatus::kInvalidJacobian, n);
  }
  const bool with_limits = in.q.size() > 0 || in.q_min.size() > 0 || in.q_max.size() > 0;
  if (with_limits) {
    if (in.q.size() != n || in.q_min.size() != n || in.q_max.size() != n ||
        !bounded(in.q, kMaxJoint) || !bounded(in.q_min, kMaxJoint) ||
        !bounded(in.q_max, kMaxJoint)) {
      return stop(ServoStatus::kInvalidJacobian, n);
    }
    for (unsigned int i = 0; i < n; ++i) {
      if (!(in.q_max[i] - in.q_min[i] > 2 * config_.joint_limit_margin)) {
        return stop(ServoStatus::kInvalidJacobian, n);
      }
    }
  }
  if (in.qdot.size() > 0 && (in.qdot.size() != n || !bounded(in.qdot, kMaxJoint))) {
    return stop(ServoStatus::kInvalidJacobian, n);
  }
  const bool in_hand = config_.mounting == CameraMounting::kEyeInHand;
  if (!in_hand && !finite_pose(in.c_M_e)) return stop(ServoStatus::kInvalidJacobian, n);

  if (!has_target_) {
    return stop(target_rejected_ ? ServoStatus::kInvalidTarget : ServoStatus::kNoTarget, n);
  }

  // Measurements.
  const bool ibvs = config_.scheme == ServoScheme::kIbvs;
  if (!in.pose_visible) return stop(ServoStatus::kFeaturesLost, n);
  if (ibvs) {
    for (bool visible : in.corner_visible) {
      if (!visible) return stop(ServoStatus::kFeaturesLost, n);
    }
    for (const vpImagePoint& p : in.corners_px) {
      if (!(std::fabs(p.get_u()) <= kMaxPixel) || !(std::fabs(p.get_v()) <= kMaxPixel)) {
        return stop(ServoStatus::kInvalidMeasurement, n);
      }
    }
  }
  if (!finite_pose(in.c_M_t) || !depths_valid(in.c_M_t)) {
    return stop(ServoStatus::kInvalidMeasurement, n);
  }

  if (choice_pending_) {
    cd_M_t_used_ = config_.choose_closest_desired
                       ? closest_desired_pose(cd_M_t_, in.c_M_t, &turned_)
                       : cd_M_t_;
    if (ibvs) {
      for (std::size_t i = 0; i < 4; ++i) {
        vpPoint p = corners_t_[i];
        p.track(cd_M_t_used_);
        s_point_star_[i].buildFrom(p.get_x(), p.get_y(), p.get_Z());
      }
    }
    choice_pending_ = false;
  }
  update_features(in);

  if (restart_) {
    t_ = 0.0;
    qdot_start_ = qdot_prev_.size() == n ? qdot_prev_ : vpColVector(n, 0.0);
    restart_ = false;
  }
  const vpHomogeneousMatrix c_M_e = in_hand ? c_M_e_in_hand_ : in.c_M_e;
  const vpVelocityTwistMatrix c_V_e(c_M_e);
  task_.set_cVe(c_V_e);
  task_.set_eJe(in.e_J_e);
  task_.computeControlLaw(t_, qdot_start_);  // L, e, J1 = sign L cVe eJe, J1+ e, P

  ServoResult r;
  // Singularities are the arm's: the conditioning of A = c_V_e e_J_e decides the damping (the
  // task Jacobian L A is also ill-conditioned for a small, far tag, which is no singularity).
  // Undamped, e1 = (L A)+ e from vpServo; damped, e1 = A_dls+ L+ e, equal to it for a full-rank
  // L and a full-row-rank A.
  const vpMatrix A = vpMatrix(c_V_e) * in.e_J_e;
  const DampedInverse dls =
      damped_pseudo_inverse(A, config_.singular_threshold, config_.max_damping);
  r.min_singular_value = dls.min_singular_value;
  r.damped = dls.damping > 0;
  vpColVector e1 = task_.e1;
  if (r.damped) {
    const vpColVector v = damped_pseudo_inverse(task_.getInteractionMatrix(), 0, 0).inverse *
                          task_.getError();
    e1 = dls.inverse * v * static_cast<double>(task_.signInteractionMatrix);
  }
  if (t_ == 0.0 || e1_initial_.size() != n) e1_initial_ = e1;
  r.gain = task_.lambda(e1);
  vpColVector qdot = -r.gain * e1;
  if (config_.continuous_start) {
    qdot += (qdot_start_ + r.gain * e1_initial_) * std::exp(-config_.mu * t_);
  }

  if (with_limits && task_.getError().sumSquare() > 1e-24) {
    const vpColVector dq = in.qdot.size() == n ? in.qdot
                           : qdot_prev_.size() == n ? qdot_prev_
                                                    : vpColVector(n, 0.0);
    const vpColVector q2 = task_.secondaryTaskJointLimitAvoidance(
        in.q, dq, in.q_min, in.q_max, config_.joint_limit_rho, config_.joint_limit_rho1,
        config_.joint_limit_lambda_tune);
    if (finite(q2) && q2.frobeniusNorm() > 0) {
      qdot += q2;
      r.joint_limited = true;
    }
  }

  r.velocity_saturated = saturate_velocity(qdot, config_.max_joint_velocity);
  r.acceleration_limited =
      limit_acceleration(qdot, qdot_prev_, config_.max_joint_acceleration, config_.period);
  if (with_limits) {
    JointClamp clamp;
    clamp.margin = config_.joint_limit_margin;
    clamp.max_velocity = config_.max_joint_velocity;
    clamp.max_acceleration = config_.max_joint_acceleration;
    clamp.period = config_.period;
    // vpServo 3.5's avoidance switches itself off when the primary task dominates: clamp too.
    r.joint_limited |= clamp_to_joint_limits(qdot, in.q, in.q_min, in.q_max, clamp);
  }
  if (!finite(qdot)) return stop(ServoStatus::kInternalError, n);

  qdot_prev_ = qdot;
  r.qdot = qdot;
  r.v_c = vpColVector(vpMatrix(c_V_e) * in.e_J_e * qdot);
  r.feature_error = task_.getError().sumSquare();
  if (in_hand) {
    const vpHomogeneousMatrix cd_M_c = cd_M_t_used_ * in.c_M_t.inverse();
    r.position_error = cd_M_c.getTranslationVector().frobeniusNorm();
    r.rotation_error = rotation_angle(cd_M_c);
  } else {
    r.position_error =
        (in.c_M_t.getTranslationVector() - cd_M_t_used_.getTranslationVector()).frobeniusNorm();
    r.rotation_error = rotation_angle(in.c_M_t.inverse() * cd_M_t_used_);
  }
  const bool converged = r.feature_error < config_.feature_tolerance &&
                         r.position_error < config_.position_tolerance &&
                         r.rotation_error < config_.rotation_tolerance;
  r.status = converged ? ServoStatus::kConverged : ServoStatus::kRunning;
  if (in.released) t_ += config_.period;
  return r;
}

}  // namespace vbc::control
