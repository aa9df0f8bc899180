#include "vbc/control/command_limits.hpp"

#include <algorithm>
#include <cmath>

namespace vbc::control {
namespace {

double max_abs(const vpColVector& v) {
  double m = 0.0;
  for (unsigned int i = 0; i < v.size(); ++i) m = std::max(m, std::fabs(v[i]));
  return m;
}

}  // namespace

bool saturate_velocity(vpColVector& qdot, double max_velocity) {
  const double m = max_abs(qdot);
  if (m <= max_velocity) return false;
  qdot *= max_velocity / m;
  return true;
}

bool limit_acceleration(vpColVector& qdot, const vpColVector& previous, double max_acceleration,
                        double period) {
  vpColVector prev = previous.size() == qdot.size() ? previous : vpColVector(qdot.size(), 0.0);
  vpColVector delta = qdot - prev;
  const double step = max_acceleration * period;
  const double m = max_abs(delta);
  if (m <= step) return false;
  qdot = prev + delta * (step / m);
  return true;
}

bool clamp_to_joint_limits(vpColVector& qdot, const vpColVector& q, const vpColVector& q_min,
                           const vpColVector& q_max, const JointClamp& c) {
  bool clamped = false;
  for (unsigned int i = 0; i < qdot.size(); ++i) {
    const double d_up = q_max[i] - c.margin - q[i];  // room toward the upper limit
    const double d_lo = q[i] - (q_min[i] + c.margin);
    // Moving toward a bound: cover at most the remaining room in one period, and no faster
    // than the speed from which the acceleration limit still stops the joint at the bound.
    const double upper = d_up > 0 ? std::min(d_up / c.period, std::sqrt(2 * c.max_acceleration * d_up))
                                  : std::max(d_up / c.period, -c.max_velocity);
    const double lower = d_lo > 0 ? -std::min(d_lo / c.period, std::sqrt(2 * c.max_acceleration * d_lo))
                                  : std::min(-d_lo / c.period, c.max_velocity);
    const double v = std::clamp(qdot[i], lower, std::max(lower, upper));
    if (v != qdot[i]) {
      qdot[i] = v;
      clamped = true;
    }
  }
  return clamped;
}

vpColVector braking_command(const vpColVector& previous, double max_acceleration, double period) {
  const double step = max_acceleration * period;
  const double m = max_abs(previous);
  if (m <= step) return vpColVector(previous.size(), 0.0);
  return previous * ((m - step) / m);
}

}  // namespace vbc::control
