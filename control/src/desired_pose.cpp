#include "vbc/control/desired_pose.hpp"

#include <cmath>

#include <visp3/core/vpThetaUVector.h>

namespace vbc::control {

double rotation_angle(const vpHomogeneousMatrix& a_M_b) {
  vpThetaUVector tu;
  a_M_b.extract(tu);
  return std::sqrt(tu.sumSquare());
}

vpHomogeneousMatrix closest_desired_pose(const vpHomogeneousMatrix& cd_M_t,
                                         const vpHomogeneousMatrix& c_M_t, bool* turned) {
  const vpHomogeneousMatrix t_M_tz(0, 0, 0, 0, 0, M_PI);  // Rz(pi) in the tag frame
  const vpHomogeneousMatrix cd_M_tz = cd_M_t * t_M_tz;
  const vpHomogeneousMatrix t_M_c = c_M_t.inverse();
  const bool use_turned = rotation_angle(cd_M_tz * t_M_c) < rotation_angle(cd_M_t * t_M_c);
  if (turned != nullptr) *turned = use_turned;
  return use_turned ? cd_M_tz : cd_M_t;
}

std::array<vpPoint, 4> tag_corners(double tag_size) {
  const double h = tag_size / 2;
  return {vpPoint(-h, -h, 0), vpPoint(h, -h, 0), vpPoint(h, h, 0), vpPoint(-h, h, 0)};
}

}  // namespace vbc::control
