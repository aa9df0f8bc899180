#include "vbc/app/loop/flat_tag.hpp"

#include <cmath>

namespace vbc::app {

vpHomogeneousMatrix level_tag_pose(const perception::TagPose& pose, const vpHomogeneousMatrix& w_M_c) {
  vpHomogeneousMatrix w_M_t = w_M_c * pose.c_M_t;
  if (pose.has_alternative) {
    const vpHomogeneousMatrix other = w_M_c * pose.alternative_c_M_t;
    if (other[2][2] > w_M_t[2][2]) w_M_t = other;  // its normal nearer the world's up
  }
  // The yaw from the tag's x on the table plane; from its y (a quarter turn back) when x is
  // nearly vertical.
  double yaw = std::atan2(w_M_t[1][0], w_M_t[0][0]);
  if (std::hypot(w_M_t[0][0], w_M_t[1][0]) < 0.3) yaw = std::atan2(w_M_t[1][1], w_M_t[0][1]) - M_PI / 2;
  return vpHomogeneousMatrix(w_M_t[0][3], w_M_t[1][3], w_M_t[2][3], 0, 0, yaw);
}

}  // namespace vbc::app
