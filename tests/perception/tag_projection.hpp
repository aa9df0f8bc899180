#pragma once
// Test support: the exact image corners of a tag at a known pose, in ViSP's pixel convention
// and TagDetection's corner order.

#include <array>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpMeterPixelConversion.h>

#include "vbc/perception/tag_pose.hpp"

namespace vbc::perception::internal {

inline std::array<vpImagePoint, 4> project_corners(const vpHomogeneousMatrix& c_M_t, double size,
                                                   const vpCameraParameters& cam) {
  std::array<vpImagePoint, 4> out;
  const auto points = tag_corner_points(size);
  for (std::size_t k = 0; k < 4; ++k) {
    vpPoint p = points[k];
    p.project(c_M_t);
    vpMeterPixelConversion::convertPoint(cam, p.get_x(), p.get_y(), out[k]);
  }
  return out;
}

}  // namespace vbc::perception::internal
