#pragma once
// Test helpers for the visual-servo tests: a camera, the tag geometry and its projection
// computed independently of VisualServo (vpPoint + vpMeterPixelConversion), and random
// initial poses with a fixed seed.

#include <array>
#include <cmath>
#include <random>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPoint.h>
#include <visp3/core/vpThetaUVector.h>

#include "vbc/control/visual_servo.hpp"

namespace vbc::control::internal {

inline vpCameraParameters test_camera() {
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(600, 600, 320, 240);
  return cam;
}

constexpr double kTagSize = 0.05;
constexpr int kWidth = 640;
constexpr int kHeight = 480;

// Tag frame 3-D corners, ViSP order, written out here rather than taken from the code.
inline std::array<vpPoint, 4> corners_3d() {
  const double h = kTagSize / 2;
  return {vpPoint(-h, -h, 0), vpPoint(h, -h, 0), vpPoint(h, h, 0), vpPoint(-h, h, 0)};
}

// Camera looking straight down the tag's z axis from `distance`.
inline vpHomogeneousMatrix facing(double distance) {
  return vpHomogeneousMatrix(0, 0, distance, M_PI, 0, 0);
}

inline double angle_of(const vpHomogeneousMatrix& M) {
  vpThetaUVector tu;
  M.extract(tu);
  return std::sqrt(tu.sumSquare());
}

// The measurement a perfect detector gives for a tag at c_M_t.
inline ServoInput measure(const vpHomogeneousMatrix& c_M_t, const vpCameraParameters& cam) {
  ServoInput in;
  in.c_M_t = c_M_t;
  auto pts = corners_3d();
  for (std::size_t i = 0; i < 4; ++i) {
    pts[i].track(c_M_t);
    vpMeterPixelConversion::convertPoint(cam, pts[i].get_x(), pts[i].get_y(), in.corners_px[i]);
  }
  in.e_J_e.eye(6);
  return in;
}

inline bool all_in_image(const ServoInput& in, double border = 10) {
  for (const auto& p : in.corners_px) {
    if (p.get_u() < border || p.get_u() > kWidth - border || p.get_v() < border ||
        p.get_v() > kHeight - border) {
      return false;
    }
  }
  return true;
}

// A random camera pose around the desired one `cd_M_t`: the camera displaced by up to
// `trans` [m] per axis (depth by -trans..+trans/2), tilted by up to `tilt` [rad] about x and
// y and turned by up to `turn` [rad] about its optical axis; resampled until the tag is in
// the image and at least 0.15 m away.
inline vpHomogeneousMatrix random_start(std::mt19937& rng, const vpHomogeneousMatrix& cd_M_t,
                                        double trans, double tilt, double turn,
                                        const vpCameraParameters& cam) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (;;) {
    const vpHomogeneousMatrix cd_M_c(trans * u(rng), trans * u(rng), trans * (u(rng) - 0.5) / 1.5,
                                     tilt * u(rng), tilt * u(rng), turn * u(rng));
    const vpHomogeneousMatrix c_M_t = cd_M_c.inverse() * cd_M_t;
    if (c_M_t[2][3] < 0.15) continue;
    if (all_in_image(measure(c_M_t, cam), 20)) return c_M_t;
  }
}

inline double max_abs(const vpColVector& v) {
  double m = 0;
  for (unsigned int i = 0; i < v.size(); ++i) m = std::max(m, std::fabs(v[i]));
  return m;
}

inline bool all_finite(const vpColVector& v) {
  for (unsigned int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// Free-flying camera: moves the camera by the twist v_c [v; w] (camera frame) for dt.
// Same integration as vpSimulatorCamera, used where the tests need c_M_t directly.
inline vpHomogeneousMatrix move_camera(const vpHomogeneousMatrix& c_M_t, const vpColVector& v_c,
                                       double dt) {
  return vpExponentialMap::direct(v_c, dt).inverse() * c_M_t;
}

}  // namespace vbc::control::internal
