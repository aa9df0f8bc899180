#include "vbc/app/loop/scene_change.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>

namespace vbc::app {
namespace {

cv::Mat grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  return g;
}

// Clears the image of each footprint's box (its eight corners' convex hull) from `mask`.
void clear_footprints(cv::Mat* mask, const std::vector<Footprint>& footprints, const vpCameraParameters& cam,
                      const vpHomogeneousMatrix& w_M_c) {
  const vpHomogeneousMatrix c_M_w = w_M_c.inverse();
  for (const Footprint& f : footprints) {
    std::vector<cv::Point> corners;
    for (int k = 0; k < 8; ++k) {
      const vpHomogeneousMatrix f_M_p(vpTranslationVector((k & 1 ? 1 : -1) * f.half_extents[0],
                                                          (k & 2 ? 1 : -1) * f.half_extents[1],
                                                          (k & 4 ? 1 : -1) * f.half_extents[2]),
                                      vpRotationMatrix());
      const vpTranslationVector c_p = (c_M_w * f.w_M_f * f_M_p).getTranslationVector();
      if (c_p[2] <= 1e-6) continue;  // behind the camera
      double u = 0, v = 0;
      vpMeterPixelConversion::convertPoint(cam, c_p[0] / c_p[2], c_p[1] / c_p[2], u, v);
      corners.emplace_back(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
    }
    if (corners.size() < 3) continue;
    std::vector<cv::Point> hull;
    cv::convexHull(corners, hull);
    cv::fillConvexPoly(*mask, hull, cv::Scalar(0));
  }
}

}  // namespace

Footprint bin_footprint(const sim::BinConfig& bin, const vpHomogeneousMatrix& w_M_k) {
  Footprint f;
  f.w_M_f = w_M_k * vpHomogeneousMatrix(0, 0, 0.5 * bin.wall_height, 0, 0, 0);
  f.half_extents = {0.5 * bin.inner_size[0] + bin.wall_thickness + 0.005,
                    0.5 * bin.inner_size[1] + bin.wall_thickness + 0.005, 0.5 * bin.wall_height};
  return f;
}

Footprint object_footprint(const sim::ObjectConfig& object, const vpTranslationVector& w_centre) {
  const std::array<double, 3> e = sim::half_extents(object);
  const double side = std::hypot(e[0], e[1]) + 0.01, top = *std::max_element(e.begin(), e.end());
  Footprint f;
  f.w_M_f = vpHomogeneousMatrix(w_centre[0], w_centre[1], top, 0, 0, 0);
  f.half_extents = {side, side, top};
  return f;
}

std::optional<vpTranslationVector> table_point_at_pixel(double u, double v, const vpCameraParameters& cam,
                                                        const vpHomogeneousMatrix& w_M_c, double height) {
  double x = 0, y = 0;
  vpPixelMeterConversion::convertPoint(cam, u, v, x, y);
  const vpRotationMatrix R = w_M_c.getRotationMatrix();
  const vpTranslationVector o = w_M_c.getTranslationVector();
  const double d[3] = {R[0][0] * x + R[0][1] * y + R[0][2], R[1][0] * x + R[1][1] * y + R[1][2],
                       R[2][0] * x + R[2][1] * y + R[2][2]};
  if (std::fabs(d[2]) < 1e-9) return std::nullopt;
  const double s = (height - o[2]) / d[2];
  if (!(s > 0)) return std::nullopt;
  return vpTranslationVector(o[0] + s * d[0], o[1] + s * d[1], height);
}

std::optional<vpTranslationVector> locate_unexplained_change(const cv::Mat& reference, const cv::Mat& now,
                                                             const vpCameraParameters& cam,
                                                             const vpHomogeneousMatrix& w_M_c, double height,
                                                             const std::vector<Footprint>& explained,
                                                             double farthest, const SceneChangeConfig& config) {
  if (reference.empty() || reference.size() != now.size()) return std::nullopt;
  cv::Mat diff, mask;
  cv::absdiff(grey(reference), grey(now), diff);
  cv::threshold(diff, mask, config.threshold, 255, cv::THRESH_BINARY);
  clear_footprints(&mask, explained, cam, w_M_c);
  if (config.open_px > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(config.open_px, config.open_px)));
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<int> order(static_cast<std::size_t>(std::max(0, n - 1)));
  std::iota(order.begin(), order.end(), 1);  // label 0 is the unchanged background
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA);
  });
  const vpTranslationVector o = w_M_c.getTranslationVector();
  for (int k : order) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) < config.min_area_px) break;
    const auto p = table_point_at_pixel(centroids.at<double>(k, 0), centroids.at<double>(k, 1), cam, w_M_c, height);
    if (p && std::hypot((*p)[0] - o[0], (*p)[1] - o[1]) <= farthest) return p;
  }
  return std::nullopt;
}

std::optional<vpTranslationVector> fallen_object_by_change(const cv::Mat& reference, const cv::Mat& now,
                                                           const vpCameraParameters& cam,
                                                           const vpHomogeneousMatrix& w_M_c,
                                                           const vpHomogeneousMatrix& w_M_b,
                                                           const sim::ObjectConfig& shape,
                                                           const std::vector<Footprint>& explained) {
  const std::array<double, 3> e = sim::half_extents(shape);
  const vpTranslationVector w_c = w_M_c.getTranslationVector(), w_base = w_M_b.getTranslationVector();
  const double nearer_than_base = std::hypot(w_base[0] - w_c[0], w_base[1] - w_c[1]) - 0.05;
  const auto w_p = locate_unexplained_change(reference, now, cam, w_M_c, *std::min_element(e.begin(), e.end()),
                                             explained, nearer_than_base);
  if (!w_p) return std::nullopt;
  const vpHomogeneousMatrix w_M_p(vpTranslationVector((*w_p)[0], (*w_p)[1], 0.0), vpRotationMatrix());
  return (w_M_b.inverse() * w_M_p).getTranslationVector();
}

}  // namespace vbc::app
