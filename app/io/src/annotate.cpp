#include "vbc/app/io/annotate.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPoint.h>

namespace vbc::app {

cv::Point2d project_point(const vpCameraParameters& cam, const vpHomogeneousMatrix& c_M_x, double x,
                          double y, double z) {
  vpPoint p(x, y, z);
  p.project(c_M_x);
  double u = 0, v = 0;
  vpMeterPixelConversion::convertPoint(cam, p.get_x(), p.get_y(), u, v);
  return {u, v};
}

cv::Point to_cv(const vpImagePoint& p) {
  return {static_cast<int>(std::lround(p.get_u())), static_cast<int>(std::lround(p.get_v()))};
}

int line_thickness(const cv::Mat& image) { return std::max(1, image.cols / 400); }

void draw_axes(cv::Mat& img, const vpCameraParameters& cam, const vpHomogeneousMatrix& c_M_x,
               double length, int thickness) {
  if (c_M_x[2][3] <= 0) return;
  const auto o = project_point(cam, c_M_x, 0, 0, 0);
  const cv::Scalar colours[3] = {{0, 0, 255}, {0, 200, 0}, {255, 0, 0}};  // x red, y green, z blue
  for (int a = 0; a < 3; ++a) {
    const auto e = project_point(cam, c_M_x, a == 0 ? length : 0, a == 1 ? length : 0,
                                 a == 2 ? length : 0);
    cv::line(img, o, e, colours[a], thickness, cv::LINE_AA);
  }
}

void draw_tag(cv::Mat& image, const perception::TrackedTag& tag, const vpCameraParameters* cam,
              double size_m, int thick) {
  const cv::Scalar outline = tag.tracked ? cv::Scalar(0, 215, 255) : cv::Scalar(0, 255, 0);
  for (std::size_t k = 0; k < 4; ++k) {
    cv::line(image, to_cv(tag.corners[k]), to_cv(tag.corners[(k + 1) % 4]), outline, thick,
             cv::LINE_AA);
  }
  cv::circle(image, to_cv(tag.corners[0]), 2 * thick, cv::Scalar(0, 0, 255), cv::FILLED);
  if (tag.pose && cam && size_m > 0) draw_axes(image, *cam, tag.pose->c_M_t, size_m / 2, thick);
  cv::putText(image, std::to_string(tag.id), to_cv(tag.center) + cv::Point(4 * thick, -4 * thick),
              cv::FONT_HERSHEY_SIMPLEX, 0.5 * thick, cv::Scalar(255, 0, 255), thick, cv::LINE_AA);
}

void draw_label(cv::Mat& image, const std::string& text, cv::Point at, const cv::Scalar& colour,
                int thick) {
  const double scale = 0.4 * thick;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thick, &baseline);
  const cv::Rect box(at, cv::Size(size.width + 4, size.height + baseline + 4));
  cv::rectangle(image, box & cv::Rect(0, 0, image.cols, image.rows), cv::Scalar(30, 30, 30), cv::FILLED);
  cv::putText(image, text, at + cv::Point(2, size.height + 2), cv::FONT_HERSHEY_SIMPLEX, scale,
              colour, thick, cv::LINE_AA);
}

}  // namespace vbc::app
