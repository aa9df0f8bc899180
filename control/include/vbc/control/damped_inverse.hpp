#pragma once
/// @file
/// Damped least-squares inverse of a task Jacobian, for servoing through and near
/// singularities (Nakamura and Hanafusa; the damping of Chiaverini, Siciliano and Egeland).

#include <visp3/core/vpMatrix.h>

namespace vbc::control {

/// The result of damped_pseudo_inverse().
struct DampedInverse {
  vpMatrix inverse;                 ///< n x m: J^T (J J^T + d^2 I)^-1, = J+ when d = 0
  double min_singular_value = 0.0;  ///< smallest of the min(m, n) singular values of J
  double damping = 0.0;             ///< d applied (0 above the threshold)
};

/// The inverse of the m x n matrix `J`: the pseudo-inverse while its smallest singular value
/// sigma is at least `threshold`, below it the damped inverse with
/// d^2 = (1 - (sigma / threshold)^2) max_damping^2, which is continuous at the threshold and
/// bounded by 1 / (2 max_damping) at the singularity. Singular values below 1e-12 times the
/// largest count as zero in the pseudo-inverse. `J` must be finite and non-empty.
DampedInverse damped_pseudo_inverse(const vpMatrix& J, double threshold, double max_damping);

}  // namespace vbc::control
