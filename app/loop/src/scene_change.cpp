#include "vbc/app/loop/scene_change.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>
#include <visp3/core/vpPixelMeterConversion.h>

namespace vbc::app {
namespace {

cv::Mat grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  return g;
}

bool explained_by(const vpTranslationVector& p, const std::vector<Footprint>& footprints) {
  return std::any_of(footprints.begin(), footprints.end(), [&](const Footprint& f) {
    return std::hypot(p[0] - f.w_centre[0], p[1] - f.w_centre[1]) < f.radius;
  });
}

}  // namespace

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
  for (int k : order) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) < config.min_area_px) break;
    const auto p = table_point_at_pixel(centroids.at<double>(k, 0), centroids.at<double>(k, 1), cam, w_M_c, height);
    if (!p || explained_by(*p, explained)) continue;
    const vpTranslationVector o = w_M_c.getTranslationVector();
    if (std::hypot((*p)[0] - o[0], (*p)[1] - o[1]) <= farthest) return p;
  }
  return std::nullopt;
}

}  // namespace vbc::app
