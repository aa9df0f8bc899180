#include "vbc/app/loop/object_roi.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMeterPixelConversion.h>

namespace vbc::app {

namespace {

// The bounding rectangle of the corners (in the camera frame), clipped to the image.
template <std::size_t N>
cv::Rect project_corners(const std::array<vpColVector, N>& c_p, const vpCameraParameters& cam,
                         const cv::Size& image_size) {
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (const vpColVector& p : c_p) {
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

}  // namespace

ObjectWindow table_window() {
  ObjectWindow w;
  w.below = 0.02;
  w.above = 0.34;
  w.from_table = true;
  return w;
}

std::optional<ObjectWindow> window_of_roi(const std::string& roi) {
  if (roi == "object_window") return ObjectWindow{};
  if (roi == "table_window") return table_window();
  return std::nullopt;
}

cv::Rect project_object_window(const vpHomogeneousMatrix& c_M_w, const vpTranslationVector& w_p_tag,
                               const vpCameraParameters& cam, const cv::Size& image_size,
                               const ObjectWindow& window) {
  std::array<vpColVector, 8> c_p;
  const double w = window.half_width;
  const double base = window.from_table ? 0.0 : w_p_tag[2];
  for (int k = 0; k < 8; ++k) {
    const vpColVector w_p({w_p_tag[0] + (k & 1 ? w : -w), w_p_tag[1] + (k & 2 ? w : -w),
                           base + (k & 4 ? window.above : -window.below), 1.0});
    c_p[static_cast<std::size_t>(k)] = c_M_w * w_p;
  }
  return project_corners(c_p, cam, image_size);
}

cv::Rect project_tag_window(const std::optional<vpHomogeneousMatrix>& c_M_w, const vpHomogeneousMatrix& c_M_tag,
                            const vpCameraParameters& cam, const cv::Size& image_size, const ObjectWindow& window) {
  if (!c_M_w) {
    ObjectWindow from_tag = window;
    from_tag.from_table = false;
    return project_object_window(c_M_tag, vpTranslationVector(), cam, image_size, from_tag);
  }
  const vpHomogeneousMatrix w_M_tag = c_M_w->inverse() * c_M_tag;
  return project_object_window(*c_M_w, w_M_tag.getTranslationVector(), cam, image_size, window);
}

cv::Rect project_object_box(const sim::ObjectConfig& object, const vpHomogeneousMatrix& c_M_o,
                            const vpCameraParameters& cam, const cv::Size& image_size) {
  const double r = sim::footprint_radius(object), h = sim::half_height(object);
  std::array<vpColVector, 8> c_p;
  for (int k = 0; k < 8; ++k) {
    c_p[static_cast<std::size_t>(k)] = c_M_o * vpColVector({(k & 1 ? r : -r), (k & 2 ? r : -r), (k & 4 ? h : -h), 1.0});
  }
  return project_corners(c_p, cam, image_size);
}

cv::Rect project_tag_box(const vpHomogeneousMatrix& c_M_t, double tag_size, const vpCameraParameters& cam,
                         const cv::Size& image_size) {
  const double h = tag_size / 2;
  std::array<vpColVector, 4> c_p;
  for (int k = 0; k < 4; ++k) {
    c_p[static_cast<std::size_t>(k)] = c_M_t * vpColVector({k & 1 ? h : -h, k & 2 ? h : -h, 0.0, 1.0});
  }
  return project_corners(c_p, cam, image_size);
}

}  // namespace vbc::app
