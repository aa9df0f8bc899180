#include "vbc/control/joint_homing.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "vbc/control/command_limits.hpp"

namespace vbc::control {

void JointHomingConfig::validate() const {
  auto check = [](const char* field, double value) {
    if (value > 0 && std::isfinite(value)) return;
    std::ostringstream msg;
    msg << "JointHomingConfig::" << field << " = " << value << ". Violated constraint: " << field
        << " > 0";
    throw std::invalid_argument(msg.str());
  };
  check("gain", gain);
  check("tolerance", tolerance);
}

JointHoming::JointHoming(JointHomingConfig config, double max_velocity, double max_acceleration)
    : config_(config), max_velocity_(max_velocity), max_acceleration_(max_acceleration) {
  config_.validate();
  if (!(max_velocity > 0) || !(max_acceleration > 0)) {
    std::ostringstream msg;
    msg << "JointHoming: max_velocity = " << max_velocity << ", max_acceleration = "
        << max_acceleration << ". Violated constraint: both > 0";
    throw std::invalid_argument(msg.str());
  }
}

void JointHoming::start(const vpColVector& qdot) {
  active_ = has_home();
  previous_ = qdot;
}

std::optional<vpColVector> JointHoming::tick(const vpColVector& q, double period) {
  if (!active_ || q.size() != home_.size()) {
    active_ = false;
    return std::nullopt;
  }
  const vpColVector err = home_ - q;
  if (err.getMaxValue() < config_.tolerance && -err.getMinValue() < config_.tolerance) {
    active_ = false;
    return std::nullopt;
  }
  vpColVector qdot = config_.gain * err;
  saturate_velocity(qdot, max_velocity_);
  limit_acceleration(qdot, previous_, max_acceleration_, period);
  previous_ = qdot;
  return qdot;
}

}  // namespace vbc::control
