#pragma once
// Test support: the pose of a camera at `eye` looking at `target`, image y pointing down the
// world z (ViSP's camera frame: x right, y down, z forward).

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

namespace vbc::test {

inline vpHomogeneousMatrix look_at(const vpColVector& eye, const vpColVector& target) {
  vpColVector z = target - eye;
  z.normalize();
  vpColVector x = vpColVector::crossProd(z, vpColVector({0, 0, 1}));
  x.normalize();
  const vpColVector y = vpColVector::crossProd(z, x);
  vpHomogeneousMatrix M;
  for (unsigned r = 0; r < 3; ++r) {
    M[r][0] = x[r];
    M[r][1] = y[r];
    M[r][2] = z[r];
    M[r][3] = eye[r];
  }
  return M;
}

}  // namespace vbc::test
