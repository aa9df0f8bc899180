#pragma once
// Test support: renders a planar texture (a printed board) seen by a camera at a known pose,
// with ViSP's radial distortion applied exactly (the kud projection model), so tests have
// ground truth for detection, pose and calibration.

#include <cmath>

#include <opencv2/imgproc.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageConvert.h>
#include <visp3/robot/vpImageSimulator.h>

namespace vbc::test {

/// Renders `texture` (8-bit grey, `px_per_m` pixels per metre, plane origin at continuous pixel
/// `origin_px`, plane x right and y up as printed, z out of the print) seen from `c_M_p` by
/// `cam` (with distortion when cam has kud). Background white.
inline vpImage<unsigned char> render_plane(const cv::Mat& texture, double px_per_m,
                                           const cv::Point2d& origin_px,
                                           const vpHomogeneousMatrix& c_M_p,
                                           const vpCameraParameters& cam, unsigned width,
                                           unsigned height) {
  vpImage<unsigned char> tex;
  vpImageConvert::convert(texture, tex);
  // Corners of the texture in the plane frame: top-left, top-right, bottom-right, bottom-left.
  const double x0 = -origin_px.x / px_per_m, x1 = (texture.cols - origin_px.x) / px_per_m;
  const double y0 = origin_px.y / px_per_m, y1 = -(texture.rows - origin_px.y) / px_per_m;
  vpColVector corners[4];
  const double xy[4][2] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (int i = 0; i < 4; ++i) {
    corners[i].resize(3);
    corners[i][0] = xy[i][0];
    corners[i][1] = xy[i][1];
    corners[i][2] = 0;
  }
  vpImageSimulator sim;
  sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
  sim.init(tex, corners);
  sim.setCameraPosition(c_M_p);
  vpCameraParameters pinhole;
  pinhole.initPersProjWithoutDistortion(cam.get_px(), cam.get_py(), cam.get_u0(), cam.get_v0());
  vpImage<unsigned char> undistorted(height, width, 255);
  sim.getImage(undistorted, pinhole);
  if (cam.get_projModel() != vpCameraParameters::perspectiveProjWithDistortion) return undistorted;

  // For each distorted pixel, the undistorted pixel that projects onto it through kud
  // (u_d = u0 + px x (1 + kud r^2)), found by fixed-point iteration.
  cv::Mat map_u(static_cast<int>(height), static_cast<int>(width), CV_32F);
  cv::Mat map_v(static_cast<int>(height), static_cast<int>(width), CV_32F);
  const double kud = cam.get_kud();
  for (unsigned i = 0; i < height; ++i) {
    for (unsigned j = 0; j < width; ++j) {
      const double xd = (j - cam.get_u0()) / cam.get_px();
      const double yd = (i - cam.get_v0()) / cam.get_py();
      double x = xd, y = yd;
      for (int it = 0; it < 20; ++it) {
        const double s = 1 + kud * (x * x + y * y);
        x = xd / s;
        y = yd / s;
      }
      map_u.at<float>(static_cast<int>(i), static_cast<int>(j)) = static_cast<float>(cam.get_u0() + cam.get_px() * x);
      map_v.at<float>(static_cast<int>(i), static_cast<int>(j)) = static_cast<float>(cam.get_v0() + cam.get_py() * y);
    }
  }
  cv::Mat src, dst;
  vpImageConvert::convert(undistorted, src);
  cv::remap(src, dst, map_u, map_v, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
  vpImage<unsigned char> out;
  vpImageConvert::convert(dst, out);
  return out;
}

}  // namespace vbc::test
