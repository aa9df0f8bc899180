#include "vbc/app/loop/fallen_object_search.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>
#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpThetaUVector.h>

#include "vbc/app/loop/flat_tag.hpp"
#include "vbc/app/loop/servo_driver.hpp"
#include "vbc/control/command_limits.hpp"
#include "vbc/control/straight_move.hpp"
#include "vbc/perception/tag_pose.hpp"

namespace vbc::app {
namespace {

void require(bool ok, const char* field, double value, const char* constraint) {
  if (!ok) {
    throw std::invalid_argument(std::string("FallenSearchConfig::") + field + " = " + std::to_string(value) +
                                ". Violated constraint: " + constraint);
  }
}

// The smallest rotation taking unit vector a onto unit vector b.
vpRotationMatrix rotation_onto(const vpColVector& a, const vpColVector& b) {
  const vpColVector axis = vpColVector::crossProd(a, b);
  const double s = axis.frobeniusNorm(), c = vpColVector::dotProd(a, b);
  if (s < 1e-12) {
    if (c > 0) return vpRotationMatrix();
    // opposite: half a turn about any axis perpendicular to a
    vpColVector p(3, 0.0);
    p[std::fabs(a[0]) < 0.9 ? 0 : 1] = 1.0;
    vpColVector q = vpColVector::crossProd(a, p);
    q.normalize();
    return vpRotationMatrix(vpThetaUVector(M_PI * q[0], M_PI * q[1], M_PI * q[2]));
  }
  const double angle = std::atan2(s, c);
  return vpRotationMatrix(vpThetaUVector(angle * axis[0] / s, angle * axis[1] / s, angle * axis[2] / s));
}

}  // namespace

void FallenSearchConfig::validate() const {
  require(view_distance > 0 && std::isfinite(view_distance), "view_distance", view_distance, "view_distance > 0");
  require(!viewpoints.empty(), "viewpoints.size()", 0, "at least one viewpoint");
  for (const Viewpoint& v : viewpoints) {
    require(std::isfinite(v.azimuth), "viewpoints[].azimuth", v.azimuth, "finite");
    require(v.elevation > 0 && v.elevation < M_PI / 2, "viewpoints[].elevation", v.elevation,
            "0 < elevation < pi/2 (straight down, the azimuth would not say how to turn)");
  }
  require(arrived_m > 0, "arrived_m", arrived_m, "arrived_m > 0");
  require(arrived_rad > 0, "arrived_rad", arrived_rad, "arrived_rad > 0");
  require(dwell_s >= 0 && std::isfinite(dwell_s), "dwell_s", dwell_s, "dwell_s >= 0");
  require(viewpoint_timeout_s > 0 && std::isfinite(viewpoint_timeout_s), "viewpoint_timeout_s",
          viewpoint_timeout_s, "viewpoint_timeout_s > 0");
}

std::vector<vpHomogeneousMatrix> fallen_search_viewpoints(const vpTranslationVector& b_point,
                                                          const vpHomogeneousMatrix& b_M_c_from,
                                                          const FallenSearchConfig& config) {
  // Toward the arm base, level; straight back along x for a point above the base.
  const double toward = std::hypot(b_point[0], b_point[1]) > 1e-9 ? std::atan2(-b_point[1], -b_point[0]) : M_PI;
  std::vector<vpHomogeneousMatrix> goals;
  vpRotationMatrix R = b_M_c_from.getRotationMatrix();
  for (const FallenSearchConfig::Viewpoint& v : config.viewpoints) {
    const double a = toward + v.azimuth;
    const double h = config.view_distance * std::cos(v.elevation);
    const vpTranslationVector eye(b_point[0] + h * std::cos(a), b_point[1] + h * std::sin(a),
                                  b_point[2] + config.view_distance * std::sin(v.elevation));
    vpColVector sight(3);
    for (unsigned int i = 0; i < 3; ++i) sight[i] = (b_point[i] - eye[i]) / config.view_distance;
    vpColVector z(3);
    for (unsigned int i = 0; i < 3; ++i) z[i] = R[i][2];
    R = rotation_onto(z, sight) * R;
    goals.emplace_back(eye, R);
  }
  return goals;
}

vpTranslationVector table_point_below(const vpHomogeneousMatrix& w_M_b, const vpHomogeneousMatrix& b_M_tcp) {
  vpHomogeneousMatrix w_M_below = w_M_b * b_M_tcp;
  w_M_below[2][3] = 0;
  return (w_M_b.inverse() * w_M_below).getTranslationVector();
}

std::optional<FallenSighting> sight_fallen_object(const std::vector<perception::TagDetection>& detections,
                                                  const sim::TagConfig& tag, const sim::ObjectConfig& shape,
                                                  const vpCameraParameters& cam, const vpHomogeneousMatrix& w_M_c) {
  for (const perception::TagDetection& d : detections) {
    if (!same_tag(d, tag)) continue;
    try {
      const perception::TagPose pose = perception::estimate_tag_pose(d.corners, cam, tag.size);
      return FallenSighting{d, level_tag_pose(pose, w_M_c), lying_grasp(shape, pose, w_M_c)};
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  return std::nullopt;
}

FallenObjectSearch::FallenObjectSearch(control::SkillConfig skill, const vpHomogeneousMatrix& e_M_c,
                                       FallenSearchConfig config)
    : skill_(std::move(skill)), e_M_c_(e_M_c), config_(std::move(config)) {
  config_.validate();
  control::validate(skill_);
}

void FallenObjectSearch::start(const vpTranslationVector& b_point, const sim::ArmInterface& arm,
                               const vpColVector& qdot) {
  const vpHomogeneousMatrix b_M_c = arm.b_M_e() * e_M_c_;
  goals_ = fallen_search_viewpoints(b_point, b_M_c, config_);
  FallenSearchConfig reversed = config_;
  std::reverse(reversed.viewpoints.begin(), reversed.viewpoints.end());
  std::vector<vpHomogeneousMatrix> other = fallen_search_viewpoints(b_point, b_M_c, reversed);
  auto away = [&](const vpHomogeneousMatrix& goal) {
    return (goal.getTranslationVector() - b_M_c.getTranslationVector()).frobeniusNorm();
  };
  if (away(other.front()) < away(goals_.front())) goals_ = std::move(other);
  next_ = 0;
  in_viewpoint_s_ = 0;
  held_s_ = 0;
  sent_ = qdot.size() == arm.dof() ? qdot : vpColVector(static_cast<unsigned int>(arm.dof()), 0.0);
}

vpColVector FallenObjectSearch::tick(const sim::ArmInterface& arm, double period) {
  skill_.servo.period = period;  // the acceleration limit is per control period
  const double a_max = skill_.servo.max_joint_acceleration;
  if (sent_.size() != arm.dof()) sent_ = vpColVector(static_cast<unsigned int>(arm.dof()), 0.0);
  auto next = [&] {
    spdlog::debug("fallen object search: viewpoint {} {} after {:.2f} s", next_,
                  held_s_ > 0 ? "reached" : "not reached", in_viewpoint_s_);
    ++next_;
    in_viewpoint_s_ = 0;
    held_s_ = 0;
  };
  vpColVector qdot;
  if (!active()) {
    qdot = control::braking_command(sent_, a_max, period);
  } else {
    in_viewpoint_s_ += period;
    const control::StraightMoveArm input{arm.b_M_e(), arm.e_J_e(), arm.q(), arm.limits().q_min, arm.limits().q_max};
    const auto step = control::straight_move_step(skill_, input, e_M_c_, goals_[next_], sent_);
    qdot = step ? step->qdot : control::braking_command(sent_, a_max, period);
    if (step && step->remaining_m < config_.arrived_m && step->remaining_rad < config_.arrived_rad) {
      held_s_ += period;
      if (held_s_ >= config_.dwell_s - 1e-9) next();
    } else if (in_viewpoint_s_ >= config_.viewpoint_timeout_s - 1e-9) {
      next();
    }
  }
  sent_ = qdot;
  return qdot;
}

}  // namespace vbc::app
