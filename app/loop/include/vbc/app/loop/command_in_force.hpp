#pragma once
// The joint speeds a policy's next controller starts from (a homing move, the skill, a stop
// after a failed tick), shared by the expert and the learned policy: the acceleration limit
// holds from the command last sent, not from the measured speeds, which lag it.

#include <cstddef>

#include <visp3/core/vpColVector.h>

#include "vbc/control/command_limits.hpp"

namespace vbc::app {

/// The policy's last command `sent`, or the `measured` speeds before its first.
inline vpColVector command_in_force(const vpColVector& sent, const vpColVector& measured) {
  return sent.size() == measured.size() ? sent : measured;
}

/// A stop within `max_acceleration` from the last command `sent` for `dof` joints at control
/// period `period`; zero speeds when nothing was sent yet.
inline vpColVector braking_stop(const vpColVector& sent, std::size_t dof, double max_acceleration, double period) {
  return sent.size() == dof ? control::braking_command(sent, max_acceleration, period)
                            : vpColVector(static_cast<unsigned>(dof), 0.0);
}

}  // namespace vbc::app
