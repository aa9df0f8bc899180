// Projects a tag at a known pose with ViSP, recovers the pose with vbc's estimate_tag_pose,
// and inverts a Jacobian with vbc's damped_pseudo_inverse; exits 0 when both agree with the
// truth (the pose within 1 mm, J J+ = I).
#include <array>
#include <cstdio>

#include <visp3/core/vpMeterPixelConversion.h>

#include "vbc/control/damped_inverse.hpp"
#include "vbc/perception/tag_pose.hpp"

int main() {
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(600, 600, 320, 240);
  const vpHomogeneousMatrix c_M_t(0.02, -0.01, 0.4, 0.1, -0.2, 0.3);
  std::array<vpPoint, 4> points = vbc::perception::tag_corner_points(0.05);
  std::array<vpImagePoint, 4> corners;
  for (std::size_t i = 0; i < 4; ++i) {
    points[i].track(c_M_t);
    vpMeterPixelConversion::convertPoint(cam, points[i].get_x(), points[i].get_y(), corners[i]);
  }
  const vbc::perception::TagPose pose = vbc::perception::estimate_tag_pose(corners, cam, 0.05);
  const double error_m = (pose.c_M_t.getTranslationVector() - c_M_t.getTranslationVector()).frobeniusNorm();

  vpMatrix J(2, 3);
  J[0][0] = 1; J[0][1] = 2; J[0][2] = 0;
  J[1][0] = 0; J[1][1] = 1; J[1][2] = 3;
  const vbc::control::DampedInverse inv = vbc::control::damped_pseudo_inverse(J, 1e-3, 0.05);
  vpMatrix identity(2, 2);
  identity.eye();
  const double inverse_error = (J * inv.inverse - identity).frobeniusNorm();

  std::printf("tag pose error %.3g m, J J+ - I %.3g\n", error_m, inverse_error);
  return error_m < 1e-3 && inverse_error < 1e-9 ? 0 : 1;
}
