#pragma once
// ViSP <-> Simbody pose conversions (private to sim).

#include <visp3/core/vpHomogeneousMatrix.h>

#include "Simbody.h"

namespace vbc::sim::internal {

inline SimTK::Transform to_simtk(const vpHomogeneousMatrix& M) {
  SimTK::Mat33 R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = M[r][c];
  }
  // Re-orthonormalise: ViSP matrices built from doubles are orthonormal to ~1e-16 already.
  return SimTK::Transform(SimTK::Rotation(R), SimTK::Vec3(M[0][3], M[1][3], M[2][3]));
}

inline vpHomogeneousMatrix to_visp(const SimTK::Transform& X) {
  vpHomogeneousMatrix M;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M[r][c] = X.R().asMat33()(r, c);
    M[r][3] = X.p()[r];
  }
  return M;
}

}  // namespace vbc::sim::internal
