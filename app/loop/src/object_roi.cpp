#include "vbc/app/loop/object_roi.hpp"

#include <algorithm>
#include <cmath>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMeterPixelConversion.h>

namespace vbc::app {

cv::Rect project_object_box(const sim::ObjectConfig& object, const vpHomogeneousMatrix& c_M_o,
                            const vpCameraParameters& cam, const cv::Size& image_size) {
  const double r = sim::footprint_radius(object), h = sim::half_height(object);
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int k = 0; k < 8; ++k) {
    const vpColVector p = c_M_o * vpColVector({(k & 1 ? r : -r), (k & 2 ? r : -r), (k & 4 ? h : -h), 1.0});
    if (p[2] <= 1e-3) return {};
    double u = 0, v = 0;
    vpMeterPixelConversion::convertPoint(cam, p[0] / p[2], p[1] / p[2], u, v);
    u0 = std::min(u0, u);
    v0 = std::min(v0, v);
    u1 = std::max(u1, u);
    v1 = std::max(v1, v);
  }
  if (!(u1 > -1e6 && v1 > -1e6 && u0 < 1e6 && v0 < 1e6)) return {};
  const cv::Rect box(cv::Point(int(std::floor(u0)), int(std::floor(v0))),
                     cv::Point(int(std::ceil(u1)), int(std::ceil(v1))));
  return box & cv::Rect(cv::Point(0, 0), image_size);
}

}  // namespace vbc::app
