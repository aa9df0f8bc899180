#include "vbc/app/loop/scripted_policy.hpp"

#include <algorithm>
#include <cmath>

#include <visp3/core/vpRxyzVector.h>
#include <visp3/core/vpThetaUVector.h>

namespace vbc::app {

namespace {

double yaw_of(const vpHomogeneousMatrix& M) { return std::atan2(M[1][0], M[0][0]); }

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// TCP pointing down (z = -z world), finger axis x at `yaw` in the table plane.
vpHomogeneousMatrix top_down(double x, double y, double z, double yaw) {
  return vpHomogeneousMatrix(vpTranslationVector(x, y, z),
                             vpRotationMatrix(vpRxyzVector(0, 0, yaw)) *
                                 vpRotationMatrix(vpRxyzVector(M_PI, 0, 0)));
}

// Of the yaws `base + k * step`, the one closest to `current`.
double nearest_yaw(double base, double step, double current) {
  double best = base, err = 1e9;
  for (int k = -8; k <= 8; ++k) {
    const double y = base + k * step;
    const double e = std::abs(wrap(y - current));
    if (e < err) {
      err = e;
      best = wrap(y);
    }
  }
  return best;
}

}  // namespace

ScriptedPolicy::ScriptedPolicy(ScriptedPolicyConfig config) : config_(config) {}

void ScriptedPolicy::reset(const Scenario& scenario, std::uint64_t) {
  scenario_ = &scenario;
  next_object_ = 0;
  retries_ = 0;
  plan_.clear();
  step_ = 0;
  homing_ = done_ = false;
  const auto& objects = scenario.sim.objects;
  const auto& bins = scenario.sim.bins;
  bin_of_.assign(objects.size(), -1);
  slot_of_.assign(objects.size(), 0);
  slots_in_bin_.assign(bins.size(), 0);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    for (std::size_t k = 0; k < bins.size() && bin_of_[i] < 0; ++k) {
      for (const std::string& c : bins[k].classes) {
        if (c == objects[i].class_name) bin_of_[i] = int(k);
      }
    }
    if (bin_of_[i] >= 0) slot_of_[i] = slots_in_bin_[bin_of_[i]]++;
  }
}

vpColVector ScriptedPolicy::dls_step(const sim::ArmInterface& arm,
                                     const vpHomogeneousMatrix& b_M_ed, double* position_error,
                                     double* rotation_error) const {
  const vpHomogeneousMatrix e_M_ed = arm.b_M_e().inverse() * b_M_ed;
  const vpThetaUVector tu(e_M_ed.getRotationMatrix());
  vpColVector v(6);
  for (unsigned i = 0; i < 3; ++i) {
    v[i] = config_.gain * e_M_ed[i][3];
    v[i + 3] = config_.gain * tu[i];
  }
  if (position_error) *position_error = e_M_ed.getTranslationVector().frobeniusNorm();
  if (rotation_error) *rotation_error = tu.getTheta();
  const double lin = std::hypot(v[0], v[1], v[2]), ang = std::hypot(v[3], v[4], v[5]);
  const double s = std::min({1.0, config_.max_speed / std::max(lin, 1e-12),
                             config_.max_angular_speed / std::max(ang, 1e-12)});
  v *= s;
  const vpMatrix J = arm.e_J_e();
  vpMatrix JJt = J * J.t();
  for (unsigned i = 0; i < JJt.getRows(); ++i) JJt[i][i] += config_.damping * config_.damping;
  vpColVector qdot = J.t() * (JJt.inverseByLU() * v);
  // Keep the direction: scale all joints if one exceeds its limit.
  double k = 1.0;
  for (unsigned i = 0; i < qdot.size(); ++i) {
    const double m = arm.limits().qdot_max[i] * 0.9;
    if (std::abs(qdot[i]) > m) k = std::min(k, m / std::abs(qdot[i]));
  }
  return qdot * k;
}

void ScriptedPolicy::plan_object(const Observation& obs) {
  const GroundTruth& gt = *obs.truth;
  const std::size_t i = next_object_;
  const GroundTruth::Object& o = gt.objects[i];
  target_ = o.name;
  plan_.clear();
  step_ = 0;
  condition_since_ = -1;
  step_start_ = obs.t;
  const double open = obs.arm->gripper_max_opening();
  const vpHomogeneousMatrix w_M_tcp = gt.w_M_b * obs.arm->b_M_e() * gt.e_M_tcp;
  const double current = std::atan2(w_M_tcp[1][0], w_M_tcp[0][0]);
  const double x = o.w_M_o[0][3], y = o.w_M_o[1][3], zc = o.w_M_o[2][3];
  const double hh = sim::half_height(o.config);
  double yaw = current;
  switch (o.config.shape) {
    case sim::ObjectShape::kBox: {
      // Fingers across the narrower horizontal side that fits the gripper.
      const bool x_fits = o.config.size[0] < open - 0.01, y_fits = o.config.size[1] < open - 0.01;
      const double base = yaw_of(o.w_M_o) + ((y_fits && (!x_fits || o.config.size[1] < o.config.size[0])) ? M_PI / 2 : 0);
      yaw = (x_fits && y_fits && std::abs(o.config.size[0] - o.config.size[1]) < 1e-6)
                ? nearest_yaw(base, M_PI / 2, current)
                : nearest_yaw(base, M_PI, current);
      break;
    }
    case sim::ObjectShape::kPen:
      yaw = nearest_yaw(yaw_of(o.w_M_o) + M_PI / 2, M_PI, current);
      break;
    default:
      break;
  }
  const double grasp_z = std::max(zc, 0.022);
  const double above = zc + hh + config_.approach_height;
  const double travel = std::max(config_.travel_height, above);
  plan_.push_back({top_down(x, y, travel, yaw), open, "approach", false});
  plan_.push_back({top_down(x, y, above, yaw), open, "pre_grasp", true});
  plan_.push_back({top_down(x, y, grasp_z, yaw), open, "descend", true});
  Waypoint grasp{top_down(x, y, grasp_z, yaw), 0.0, "grasp", true, Waypoint::Wait::kHolding, 0.1};
  plan_.push_back(grasp);
  plan_.push_back({top_down(x, y, travel, yaw), 0.0, "lift", false});
  // The slot: bins receiving several objects get them side by side along the bin's y.
  const int k = bin_of_[i];
  if (k < 0) return;  // no bin accepts it: leave it (the episode fails)
  const sim::BinConfig& bin = gt.bins[k].config;
  const int n = slots_in_bin_[k];
  const double offset = (slot_of_[i] - (n - 1) / 2.0) * bin.inner_size[1] / std::max(n, 1);
  const vpColVector p_k = bin.w_M_k * vpColVector({0.0, offset, 0.0, 1.0});
  const double place_z = grasp_z - zc + hh + 0.008;  // object bottom 8 mm above the floor
  plan_.push_back({top_down(p_k[0], p_k[1], travel, yaw), 0.0, "transport", false});
  plan_.push_back({top_down(p_k[0], p_k[1], place_z, yaw), 0.0, "place", true});
  plan_.push_back({top_down(p_k[0], p_k[1], place_z, yaw), open, "release", false,
                   Waypoint::Wait::kReleased, 0.3});
  plan_.push_back({top_down(p_k[0], p_k[1], travel, yaw), open, "retreat", false});
}

void ScriptedPolicy::plan_home(const Observation& obs) {
  plan_.clear();
  step_ = 0;
  step_start_ = obs.t;
  condition_since_ = -1;
  target_.clear();
  const GroundTruth& gt = *obs.truth;
  const vpHomogeneousMatrix w_M_tcp = gt.w_M_b * obs.arm->b_M_e() * gt.e_M_tcp;
  plan_.push_back({top_down(0.30, 0.0, 0.25, std::atan2(w_M_tcp[1][0], w_M_tcp[0][0])),
                   obs.arm->gripper_max_opening(), "retreat", false});
  homing_ = true;
}

Action ScriptedPolicy::act(const Observation& obs) {
  Action a;
  a.qdot = vpColVector(static_cast<unsigned>(obs.arm->dof()), 0.0);
  a.gripper = obs.arm->gripper_max_opening();
  if (!obs.truth || !scenario_) {
    a.done = true;  // cannot work without ground truth
    return a;
  }
  if (done_) {
    a.done = true;
    a.phase = "retreat";
    return a;
  }
  if (plan_.empty() || step_ >= plan_.size()) {
    if (homing_) {
      done_ = true;
      a.done = true;
      a.phase = "retreat";
      return a;
    }
    const auto& objects = obs.truth->objects;
    while (next_object_ < objects.size() && objects[next_object_].config.distractor) ++next_object_;
    if (next_object_ < objects.size()) {
      plan_object(obs);
    } else {
      plan_home(obs);
    }
  }
  const Waypoint& w = plan_[step_];
  const GroundTruth& gt = *obs.truth;
  const vpHomogeneousMatrix b_M_ed = gt.w_M_b.inverse() * w.w_M_tcp * gt.e_M_tcp.inverse();
  double pos_err = 0, rot_err = 0;
  a.qdot = dls_step(*obs.arm, b_M_ed, &pos_err, &rot_err);
  a.gripper = w.gripper;
  a.phase = w.phase;
  a.target_object = target_;
  const double tol = w.fine ? config_.fine_tolerance : config_.coarse_tolerance;
  bool met = pos_err < tol && rot_err < (w.fine ? 0.01 : 0.03);
  if (w.wait == Waypoint::Wait::kHolding) met = obs.arm->holding();
  if (w.wait == Waypoint::Wait::kReleased) met = !obs.arm->holding();
  if (met && condition_since_ < 0) condition_since_ = obs.t;
  const bool finished = met && obs.t - condition_since_ >= w.dwell;
  const bool timed_out = obs.t - step_start_ > config_.waypoint_timeout;
  if (finished || timed_out) {
    if (w.wait == Waypoint::Wait::kHolding && !met) {
      // Grasp failed: back up and re-plan from the object's current pose, or give it up.
      if (retries_++ < config_.grasp_retries) {
        plan_object(obs);
        return a;
      }
      retries_ = 0;
      ++next_object_;
      plan_.clear();
      return a;
    }
    ++step_;
    step_start_ = obs.t;
    condition_since_ = -1;
    if (step_ >= plan_.size() && !homing_) {
      ++next_object_;
      retries_ = 0;
      plan_.clear();
    }
  }
  return a;
}

}  // namespace vbc::app
