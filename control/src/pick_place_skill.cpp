#include "vbc/control/pick_place_skill.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpPoint.h>

#include "vbc/control/command_limits.hpp"
#include "vbc/control/desired_pose.hpp"
#include "vbc/control/straight_move.hpp"

namespace vbc::control {
namespace {

bool finite(const vpArray2D<double>& a) {  // and of sane magnitude
  for (unsigned int i = 0; i < a.size(); ++i) {
    if (!(std::fabs(a.data[i]) < 1e6)) return false;  // also false for NaN
  }
  return true;
}

double angle_of(const vpHomogeneousMatrix& M) { return rotation_angle(M); }

bool is_servo_phase(Phase p) {
  return p == Phase::kApproach || p == Phase::kPreGrasp || p == Phase::kTransport;
}

bool is_move_phase(Phase p) {
  return p == Phase::kDescend || p == Phase::kLift || p == Phase::kPlace ||
         p == Phase::kRetreat;
}

}  // namespace

std::string_view status_name(SkillStatus status) {
  switch (status) {
    case SkillStatus::kRunning: return "running";
    case SkillStatus::kPhaseDone: return "phase_done";
    case SkillStatus::kHolding: return "holding";
    case SkillStatus::kFailed: return "failed";
  }
  return "unknown";
}

std::string_view failure_name(SkillFailure failure) {
  switch (failure) {
    case SkillFailure::kNone: return "none";
    case SkillFailure::kTimeout: return "timeout";
    case SkillFailure::kFeaturesLost: return "features_lost";
    case SkillFailure::kInvalidInput: return "invalid_input";
    case SkillFailure::kInvalidTarget: return "invalid_target";
  }
  return "unknown";
}

PickPlaceSkill::PickPlaceSkill(const SkillConfig& config, const vpCameraParameters& cam,
                               const vpHomogeneousMatrix& e_M_c, const vpHomogeneousMatrix& e_M_g)
    : config_((validate(config), config)),
      e_M_c_(e_M_c),
      e_M_g_(e_M_g),
      g_M_c_(e_M_g.inverse() * e_M_c),
      servo_(object_servo_config(config), cam, e_M_c),
      bin_servo_(bin_servo_config(config), cam, e_M_c) {
  if (!finite(e_M_g) || !e_M_g.isAnHomogeneousMatrix(1e-6)) {
    throw std::invalid_argument("PickPlaceSkill: e_M_g is not a finite rigid transformation");
  }
  task_.grasp_height = config_.grasp_height;
}

void PickPlaceSkill::set_task(const SkillTask& task) {
  if (!(task.grasp_height < config_.pre_grasp_height)) {
    std::ostringstream msg;
    msg << "SkillTask::grasp_height = " << task.grasp_height
        << ". Violated constraint: grasp_height < SkillConfig::pre_grasp_height ("
        << config_.pre_grasp_height << ")";
    throw std::invalid_argument(msg.str());
  }
  if (task.place_height && !(*task.place_height < config_.transport_height)) {
    std::ostringstream msg;
    msg << "SkillTask::place_height = " << *task.place_height
        << ". Violated constraint: place_height < SkillConfig::transport_height ("
        << config_.transport_height << ")";
    throw std::invalid_argument(msg.str());
  }
  if (!std::isfinite(task.grasp_yaw) || !std::isfinite(task.grasp_offset)) {
    throw std::invalid_argument("SkillTask::grasp_yaw or grasp_offset is not finite");
  }
  if (!finite(task.tag_M_place) || !task.tag_M_place.isAnHomogeneousMatrix(1e-6)) {
    throw std::invalid_argument("SkillTask::tag_M_place is not a finite rigid transformation");
  }
  task_ = task;
  phase_.reset();
  b_M_target_seen_.reset();
  b_M_bin_seen_.reset();
}

ServoConfig PickPlaceSkill::object_servo_config(const SkillConfig& config) {
  ServoConfig c = config.servo;
  c.gain_at_zero *= config.approach_gain_scale;
  c.gain_at_infinity *= config.approach_gain_scale;
  c.gain_slope_at_zero *= config.approach_gain_scale;
  return c;
}

ServoConfig PickPlaceSkill::bin_servo_config(const SkillConfig& config) {
  ServoConfig c = config.servo;
  if (config.bin_tag_size > 0) c.tag_size = config.bin_tag_size;
  // The place point may lie beside the bin tag: turning the goal by pi about the tag's centre
  // would move it, so the bin servo keeps the goal as given (transport_yaw() chooses the yaw).
  c.choose_closest_desired = false;
  return c;
}

vpHomogeneousMatrix PickPlaceSkill::desired_tag_pose(double tcp_height,
                                                     const vpHomogeneousMatrix& t_M_p,
                                                     double yaw) const {
  const vpHomogeneousMatrix p_M_g = vpHomogeneousMatrix(0, 0, tcp_height, 0, 0, yaw) *
                                    vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0);  // z into the tag
  return (t_M_p * p_M_g * g_M_c_).inverse();
}

vpHomogeneousMatrix PickPlaceSkill::transport_point() const {
  vpHomogeneousMatrix t_M_p = task_.tag_M_place;
  for (unsigned int i = 0; i < 3; ++i) t_M_p[i][3] *= config_.transport_fraction;
  return t_M_p;
}

std::optional<PickPlaceSkill::ImageBox> PickPlaceSkill::held_object_image_box() const {
  const std::array<double, 3>& e = task_.held_half_extents;
  if (e[0] <= 0 || e[1] <= 0 || e[2] <= 0) return std::nullopt;
  // The held object's box in the TCP frame: centred on the grasp point, which descend shifted
  // grasp_offset toward the camera (see move_phase), so the centre lies that far the other way.
  const double side = g_M_c_[1][3] < 0 ? -1.0 : 1.0;
  const vpHomogeneousMatrix c_M_g = g_M_c_.inverse();
  const vpCameraParameters& cam = bin_servo_.camera();
  ImageBox box{HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
  for (int k = 0; k < 8; ++k) {
    vpPoint p((k & 1 ? 1 : -1) * e[0], -side * task_.grasp_offset + (k & 2 ? 1 : -1) * e[1],
              (k & 4 ? 1 : -1) * e[2]);
    p.track(c_M_g);
    if (p.get_Z() <= config_.servo.min_depth) {
      return ImageBox{-HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL};  // wraps the camera: all of it
    }
    const double u = cam.get_u0() + p.get_x() * cam.get_px(), v = cam.get_v0() + p.get_y() * cam.get_py();
    box.u_lo = std::min(box.u_lo, u), box.u_hi = std::max(box.u_hi, u);
    box.v_lo = std::min(box.v_lo, v), box.v_hi = std::max(box.v_hi, v);
  }
  return box;
}

double PickPlaceSkill::transport_yaw(const SkillObservation* obs) const {
  // Visibility score: how far toward the image border the bin tag's corners fall, relative
  // to the principal point (the image taken as 2 u0 x 2 v0); lower is better.
  const vpCameraParameters& cam = bin_servo_.camera();
  const double h = bin_servo_.config().tag_size / 2;
  const std::optional<ImageBox> held = held_object_image_box();
  constexpr int kCandidates = 72;
  std::array<double, kCandidates> score{};
  double best = HUGE_VAL;
  for (int i = 0; i < kCandidates; ++i) {
    const double yaw = i * 2 * M_PI / kCandidates;
    const vpHomogeneousMatrix c_M_t =
        desired_tag_pose(config_.transport_height, transport_point(), yaw);
    double s = 0;
    double u_lo = HUGE_VAL, u_hi = -HUGE_VAL, v_lo = HUGE_VAL, v_hi = -HUGE_VAL;
    for (vpPoint p : {vpPoint(-h, -h, 0), vpPoint(h, -h, 0), vpPoint(h, h, 0), vpPoint(-h, h, 0)}) {
      p.track(c_M_t);
      if (p.get_Z() <= config_.servo.min_depth) s = HUGE_VAL;
      const double du = std::fabs(p.get_x() * cam.get_px()) / cam.get_u0();
      const double dv = std::fabs(p.get_y() * cam.get_py()) / cam.get_v0();
      s = std::max(s, std::max(du, dv));
      const double u = cam.get_u0() + p.get_x() * cam.get_px(), v = cam.get_v0() + p.get_y() * cam.get_py();
      u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u), v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
    }
    // The tag with its white border (an eighth of the black square each side) and as much
    // again of margin must not touch the part of the image the held object covers.
    if (held) {
      const double pad = 0.25 * std::max(u_hi - u_lo, v_hi - v_lo);
      if (u_hi + pad > held->u_lo && u_lo - pad < held->u_hi && v_hi + pad > held->v_lo &&
          v_lo - pad < held->v_hi) {
        s = HUGE_VAL;
      }
    }
    score[static_cast<std::size_t>(i)] = s;
    best = std::min(best, s);
  }
  // Among the yaws that keep the tag about as well in view, the one that turns the tool least
  // about its approach axis, keeping the last joint (which turns the tool about that axis)
  // away from its limits: the servo takes the short way round, so choosing the yaw for view
  // alone lets that joint drift one transport after another until it sits on its limit.
  std::optional<vpHomogeneousMatrix> b_M_k;
  if (obs != nullptr) {
    b_M_k = obs->b_M_bin ? obs->b_M_bin : b_M_bin_seen_;
    if (b_M_k && (!finite(*b_M_k) || !b_M_k->isAnHomogeneousMatrix(1e-6) ||
                  !valid_arm_input(*obs))) {
      b_M_k.reset();
    }
  }
  double best_yaw = 0.0, best_cost = HUGE_VAL;
  for (int i = 0; i < kCandidates; ++i) {
    const double s = score[static_cast<std::size_t>(i)];
    // within the slack of the best, and inside 90 % of the half image unless the best is not
    if (!(s <= best + config_.transport_view_slack) || (s > 0.9 && s > best)) continue;
    const double yaw = i * 2 * M_PI / kCandidates;
    double cost = s;  // without the arm's state: the best view
    if (b_M_k) {
      const vpHomogeneousMatrix b_M_goal =
          *b_M_k * desired_tag_pose(config_.transport_height, transport_point(), yaw).inverse() *
          g_M_c_.inverse();
      const vpHomogeneousMatrix g_M_goal = (obs->b_M_e * e_M_g_).inverse() * b_M_goal;
      const double turn = std::atan2(g_M_goal[1][0], g_M_goal[0][0]);  // about the approach axis
      cost = std::fabs(turn);
      const unsigned int last = obs->q.size() - 1;
      if (obs->q.size() > 0 && obs->q_min.size() == obs->q.size()) {
        const double q_end = obs->q[last] + turn;
        const double margin = config_.transport_joint_margin;
        if (q_end < obs->q_min[last] + margin || q_end > obs->q_max[last] - margin) cost += 10;
      }
    }
    if (cost < best_cost - 1e-12) {
      best_cost = cost;
      best_yaw = yaw;
    }
  }
  return best_yaw;
}

double PickPlaceSkill::gripper_for(Phase p) const {
  switch (p) {
    case Phase::kGrasp:
    case Phase::kLift:
    case Phase::kTransport:
    case Phase::kPlace:
      return config_.gripper_closed;
    default:
      return config_.gripper_open;
  }
}

void PickPlaceSkill::reset() noexcept { phase_.reset(); }

void PickPlaceSkill::continue_from(const vpColVector& qdot) noexcept {
  if (qdot.size() > 0 && finite(qdot)) qdot_prev_ = qdot;
}

void PickPlaceSkill::enter(Phase phase, const SkillObservation& obs) {
  phase_ = phase;
  ticks_ = 0;
  lost_frames_ = 0;
  release_ticks_ = 0;
  done_ = false;
  failed_ = false;
  failure_ = SkillFailure::kNone;
  move_started_ = false;
  seen_in_phase_ = false;
  const unsigned int n = obs.e_J_e.getCols();
  if (qdot_prev_.size() != n) {
    qdot_prev_ = obs.qdot.size() == n && finite(obs.qdot) ? obs.qdot : vpColVector(n, 0.0);
  }
  // The servo continues from the command in force (continuous start, acceleration limit).
  VisualServo& servo = phase == Phase::kTransport ? bin_servo_ : servo_;
  servo.reset(qdot_prev_);
  double height = 0;
  switch (phase) {
    case Phase::kApproach: height = config_.approach_height; break;
    case Phase::kPreGrasp: height = config_.pre_grasp_height; break;
    case Phase::kTransport: height = config_.transport_height; break;
    default: return;
  }
  const bool to_bin = phase == Phase::kTransport;
  if (to_bin) transport_yaw_ = transport_yaw(&obs);
  const vpHomogeneousMatrix target =
      to_bin ? desired_tag_pose(height, transport_point(), transport_yaw_)
             : desired_tag_pose(height, vpHomogeneousMatrix(), task_.grasp_yaw);
  if (servo.set_target(target) != ServoStatus::kRunning) {
    failed_ = true;
    failure_ = SkillFailure::kInvalidTarget;
  }
}

void PickPlaceSkill::hold(SkillCommand& out, const SkillObservation& obs) {
  if (qdot_prev_.size() == 0 && obs.e_J_e.getCols() <= 64) {
    qdot_prev_.resize(obs.e_J_e.getCols(), true);
  }
  out.qdot = braking_command(qdot_prev_, config_.servo.max_joint_acceleration,
                             config_.servo.period);
}

void PickPlaceSkill::lost(SkillCommand& out, SkillFailure failure) {
  ++lost_frames_;
  out.status = SkillStatus::kHolding;
  if (lost_frames_ >= config_.max_lost_frames) {
    failed_ = true;
    failure_ = failure;
  }
}

void PickPlaceSkill::servo_phase(const SkillObservation& obs, VisualServo& servo,
                                 const TagView& tag, SkillCommand& out) {
  const bool to_bin = phase_ == Phase::kTransport;
  const bool blind = task_.blind && !to_bin;
  const bool may_steer = blind || (phase_ != Phase::kPreGrasp && !seen_in_phase_);
  if (!blind && !tag.visible && !may_steer) {
    // seen in this phase, then lost: the servo holds still and brakes (fall through below)
  } else if (blind || !tag.visible) {
    // Out of view: steer toward the goal from the tag's estimated pose, if there is one.
    std::optional<vpHomogeneousMatrix> b_M_t = to_bin ? obs.b_M_bin : obs.b_M_target;
    if (!b_M_t) b_M_t = to_bin ? b_M_bin_seen_ : b_M_target_seen_;
    const double h = phase_ == Phase::kApproach   ? config_.approach_height
                     : phase_ == Phase::kPreGrasp ? config_.pre_grasp_height
                                                  : config_.transport_height;
    if (b_M_t && valid_arm_input(obs) && finite(*b_M_t) && b_M_t->isAnHomogeneousMatrix(1e-6)) {
      // the TCP goal in the base frame, = b_M_t * (desired c_M_t)^-1 * c_M_g
      const vpHomogeneousMatrix c_M_g = g_M_c_.inverse();
      const vpHomogeneousMatrix b_M_g = obs.b_M_e * e_M_g_;
      if (to_bin) {
        b_M_g_goal_ = *b_M_t * desired_tag_pose(h, transport_point(), transport_yaw_).inverse() * c_M_g;
      } else {
        // a square tag: the goal turned by pi about the tag normal is as good, take the closer
        const vpHomogeneousMatrix a =
            *b_M_t * desired_tag_pose(h, vpHomogeneousMatrix(), task_.grasp_yaw).inverse() * c_M_g;
        const vpHomogeneousMatrix b =
            *b_M_t *
            desired_tag_pose(h, vpHomogeneousMatrix(), task_.grasp_yaw + M_PI).inverse() *
            c_M_g;
        b_M_g_goal_ = angle_of(b_M_g.inverse() * a) <= angle_of(b_M_g.inverse() * b) ? a : b;
      }
      const bool moved = straight_move(obs, out);
      if (moved && (out.move_remaining > config_.move_tolerance || blind)) {
        lost_frames_ = 0;
        // blind: the goal is where the estimate puts it, and no tag will refine it
        out.status = out.move_remaining > config_.move_tolerance ? SkillStatus::kRunning : SkillStatus::kPhaseDone;
        return;
      }
      // arrived (or malformed input) and still no tag: count it as lost
    } else {
      hold(out, obs);
    }
    lost(out, SkillFailure::kFeaturesLost);
    return;
  }
  if (tag.visible) seen_in_phase_ = true;
  if (!last_tick_servo_) servo.reset(qdot_prev_);  // continue from the steering command
  ServoInput in;
  in.corners_px = tag.corners_px;
  in.pose_visible = tag.visible;
  in.c_M_t = tag.c_M_t;
  in.e_J_e = obs.e_J_e;
  if (obs.q_min.size() > 0 || obs.q_max.size() > 0) {
    in.q = obs.q;
    in.q_min = obs.q_min;
    in.q_max = obs.q_max;
  }
  in.qdot = obs.qdot;
  out.servo = servo.tick(in);
  out.servoing = true;
  out.qdot = out.servo.qdot;  // on a stop status: the servo's braking command
  switch (out.servo.status) {
    case ServoStatus::kRunning:
    case ServoStatus::kConverged: {
      lost_frames_ = 0;
      const bool coarse = phase_ == Phase::kApproach;
      const double tp = coarse ? config_.approach_position_tolerance : config_.position_tolerance;
      const double tr = coarse ? config_.approach_rotation_tolerance : config_.rotation_tolerance;
      out.status = out.servo.position_error < tp && out.servo.rotation_error < tr
                       ? SkillStatus::kPhaseDone
                       : SkillStatus::kRunning;
      return;
    }
    case ServoStatus::kFeaturesLost:
      lost(out, SkillFailure::kFeaturesLost);
      return;
    case ServoStatus::kNoTarget:
    case ServoStatus::kInvalidTarget:
      failed_ = true;
      failure_ = SkillFailure::kInvalidTarget;
      return;
    default:
      lost(out, SkillFailure::kInvalidInput);
      return;
  }
}

bool PickPlaceSkill::valid_arm_input(const SkillObservation& obs) const {
  const unsigned int n = obs.e_J_e.getCols();
  const bool with_limits = obs.q_min.size() > 0 || obs.q_max.size() > 0;
  const bool limits_ok = !with_limits || (obs.q.size() == n && obs.q_min.size() == n &&
                                          obs.q_max.size() == n && finite(obs.q) &&
                                          finite(obs.q_min) && finite(obs.q_max));
  return obs.e_J_e.getRows() == 6 && n > 0 && n <= 64 && finite(obs.e_J_e) && limits_ok &&
         finite(obs.b_M_e) && obs.b_M_e.isAnHomogeneousMatrix(1e-6);
}

void PickPlaceSkill::remember(const SkillObservation& obs) {
  if (!finite(obs.b_M_e) || !obs.b_M_e.isAnHomogeneousMatrix(1e-6)) return;
  const vpHomogeneousMatrix b_M_c = obs.b_M_e * e_M_c_;
  auto sighting = [&](const TagView& v) -> std::optional<vpHomogeneousMatrix> {
    if (!v.visible || !finite(v.c_M_t) || !v.c_M_t.isAnHomogeneousMatrix(1e-6)) return std::nullopt;
    return b_M_c * v.c_M_t;
  };
  if (auto b = sighting(obs.bin)) b_M_bin_seen_ = b;
  if (obs.holding) {
    b_M_target_seen_.reset();  // it moves with the gripper now
  } else if (auto t = sighting(obs.target)) {
    b_M_target_seen_ = t;
  }
}

void PickPlaceSkill::move_phase(const SkillObservation& obs, SkillCommand& out) {
  if (!valid_arm_input(obs)) {
    hold(out, obs);
    lost(out, SkillFailure::kInvalidInput);
    return;
  }
  lost_frames_ = 0;
  if (!move_started_) {
    const vpHomogeneousMatrix b_M_g = obs.b_M_e * e_M_g_;
    auto up = [](double dz) { return vpHomogeneousMatrix(0, 0, dz, 0, 0, 0); };
    switch (*phase_) {
      case Phase::kDescend:
      {
        // down to the grasp, and grasp_offset sideways toward the wrist camera's side
        const double side = g_M_c_[1][3] < 0 ? -1.0 : 1.0;
        b_M_g_goal_ = b_M_g * vpHomogeneousMatrix(0, side * task_.grasp_offset,
                                                  config_.pre_grasp_height - task_.grasp_height,
                                                  0, 0, 0);
      }
        break;
      case Phase::kLift: b_M_g_goal_ = up(config_.lift_height) * b_M_g; break;
      case Phase::kPlace: {
        // Over the place point from the bin tag's last pose, else straight down.
        std::optional<vpHomogeneousMatrix> b_M_k = b_M_bin_seen_ ? b_M_bin_seen_ : obs.b_M_bin;
        if (b_M_k && finite(*b_M_k) && b_M_k->isAnHomogeneousMatrix(1e-6)) {
          const double h = task_.place_height ? *task_.place_height
                                              : config_.transport_height - config_.place_drop;
          b_M_g_goal_ = *b_M_k * desired_tag_pose(h, task_.tag_M_place, transport_yaw_).inverse() *
                        g_M_c_.inverse();
        } else {
          b_M_g_goal_ = up(-config_.place_drop) * b_M_g;
        }
        break;
      }
      default: b_M_g_goal_ = up(config_.retreat_height) * b_M_g; break;
    }
    move_started_ = true;
  }
  if (done_) {
    hold(out, obs);
    out.status = SkillStatus::kPhaseDone;
    return;
  }
  if (!straight_move(obs, out)) {
    lost(out, SkillFailure::kInvalidInput);
    return;
  }
  if (out.move_remaining < config_.move_tolerance) {
    done_ = true;
    hold(out, obs);
    out.status = SkillStatus::kPhaseDone;
    return;
  }
  out.status = SkillStatus::kRunning;
}

bool PickPlaceSkill::straight_move(const SkillObservation& obs, SkillCommand& out) {
  if (!valid_arm_input(obs)) {
    hold(out, obs);
    return false;
  }
  const StraightMoveArm arm{obs.b_M_e, obs.e_J_e, obs.q, obs.q_min, obs.q_max};
  const std::optional<StraightMoveStep> step = straight_move_step(config_, arm, e_M_g_, b_M_g_goal_, qdot_prev_);
  out.move_remaining = step ? step->remaining_m : 0.0;
  if (!step) {
    hold(out, obs);
    return false;
  }
  out.qdot = step->qdot;
  return true;
}

SkillCommand PickPlaceSkill::tick(const SkillObservation& obs, Phase phase) noexcept {
  try {
    return tick_impl(obs, phase);
  } catch (...) {
    SkillCommand out;
    out.phase = phase;
    out.status = SkillStatus::kFailed;
    out.failure = SkillFailure::kInvalidInput;
    out.gripper = gripper_for(phase);
    try {
      out.qdot = braking_command(qdot_prev_, config_.servo.max_joint_acceleration,
                                 config_.servo.period);
      qdot_prev_ = out.qdot;
    } catch (...) {
    }
    return out;
  }
}

SkillCommand PickPlaceSkill::tick_impl(const SkillObservation& obs, Phase phase) {
  if (!phase_ || *phase_ != phase) enter(phase, obs);
  ++ticks_;
  remember(obs);
  SkillCommand out;
  out.phase = phase;
  out.gripper = gripper_for(phase);
  out.phase_time = ticks_ * config_.servo.period;
  if (!failed_ && out.phase_time > config_.phase_timeout[static_cast<std::size_t>(phase)] + 1e-9) {
    failed_ = true;
    failure_ = SkillFailure::kTimeout;
  }
  if (!failed_) {
    if (is_servo_phase(phase)) {
      if (phase == Phase::kTransport) {
        servo_phase(obs, bin_servo_, obs.bin, out);
      } else {
        servo_phase(obs, servo_, obs.target, out);
      }
    } else if (is_move_phase(phase)) {
      move_phase(obs, out);
    } else {  // grasp, release: hold still and work the gripper
      hold(out, obs);
      if (phase == Phase::kGrasp) {
        done_ = done_ || obs.holding;
      } else {
        ++release_ticks_;
        done_ = done_ || (!obs.holding && release_ticks_ >= config_.release_frames);
      }
      out.status = done_ ? SkillStatus::kPhaseDone : SkillStatus::kRunning;
    }
  }
  if (failed_) {
    if (!out.servoing || is_servoing(out.servo.status)) hold(out, obs);
    out.status = SkillStatus::kFailed;
    out.failure = failure_;
  }
  out.lost_frames = lost_frames_;
  last_tick_servo_ = out.servoing;
  qdot_prev_ = out.qdot;
  return out;
}

}  // namespace vbc::control
