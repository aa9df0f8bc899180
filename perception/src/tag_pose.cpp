#include "vbc/perception/tag_pose.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <visp3/core/vpException.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>
#include <visp3/vision/vpPose.h>

namespace vbc::perception {
namespace {

// Two refined candidates closer than this are the same minimum (VVS stops early in the flat
// valley of a nearly fronto-parallel tag, leaving copies of one minimum a few 0.01 rad apart).
constexpr double kSameRotationRad = 0.05;
constexpr double kSameTranslationM = 5e-3;
// With a previous pose, a solution at most this much worse than the best may be chosen.
constexpr double kPreviousRmsRatio = 2.0;
constexpr double kPreviousRmsSlackPx = 0.5;
// An initial estimate fitting worse than this (px) is not trusted alone.
constexpr double kMaxInitRmsPx = 5.0;

struct Candidate {
  vpHomogeneousMatrix c_M_t;
  double rms_px;
};

bool same_minimum(const vpHomogeneousMatrix& a, const vpHomogeneousMatrix& b) {
  return rotation_distance_rad(a, b) < kSameRotationRad &&
         (a.getTranslationVector() - b.getTranslationVector()).frobeniusNorm() < kSameTranslationM;
}

bool finite_pose(const vpHomogeneousMatrix& M) {
  for (unsigned i = 0; i < 3; ++i) {
    for (unsigned j = 0; j < 4; ++j) {
      if (!std::isfinite(M[i][j])) return false;
    }
  }
  return true;
}

// True for a strictly convex quadrilateral of at least kMinQuadAreaPx2 (either winding): the
// image of a square seen from its front. Collinear or crossed corners have no pose.
bool convex_quad(const std::array<vpImagePoint, 4>& c) {
  constexpr double kMinQuadAreaPx2 = 1.0;
  int sign = 0;
  double area2 = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    const vpImagePoint& a = c[k];
    const vpImagePoint& b = c[(k + 1) % 4];
    const vpImagePoint& n = c[(k + 2) % 4];
    const double cross = (b.get_u() - a.get_u()) * (n.get_v() - b.get_v()) -
                         (b.get_v() - a.get_v()) * (n.get_u() - b.get_u());
    const int s = (cross > 0) - (cross < 0);
    if (s == 0 || (sign != 0 && s != sign)) return false;
    sign = s;
    area2 += a.get_u() * b.get_v() - b.get_u() * a.get_v();
  }
  return std::abs(area2) / 2.0 >= kMinQuadAreaPx2;
}

}  // namespace

void check_camera_parameters(const vpCameraParameters& cam) {
  const auto bad = [](const char* name, double v, const char* rule) {
    std::ostringstream os;
    os << "camera parameter " << name << " = " << v << ". Violated constraint: " << rule;
    throw std::invalid_argument(os.str());
  };
  if (!(cam.get_px() > 0.0) || !std::isfinite(cam.get_px())) bad("px", cam.get_px(), "0 < px < inf");
  if (!(cam.get_py() > 0.0) || !std::isfinite(cam.get_py())) bad("py", cam.get_py(), "0 < py < inf");
  if (!std::isfinite(cam.get_u0())) bad("u0", cam.get_u0(), "finite");
  if (!std::isfinite(cam.get_v0())) bad("v0", cam.get_v0(), "finite");
  if (!std::isfinite(cam.get_kud())) bad("kud", cam.get_kud(), "finite");
  if (!std::isfinite(cam.get_kdu())) bad("kdu", cam.get_kdu(), "finite");
}

std::array<vpPoint, 4> tag_corner_points(double tag_size_m) {
  const double h = tag_size_m / 2.0;
  return {vpPoint(-h, -h, 0.0), vpPoint(h, -h, 0.0), vpPoint(h, h, 0.0), vpPoint(-h, h, 0.0)};
}

double rotation_distance_rad(const vpHomogeneousMatrix& a_M_x, const vpHomogeneousMatrix& a_M_y) {
  const vpRotationMatrix x_R_y = a_M_x.getRotationMatrix().inverse() * a_M_y.getRotationMatrix();
  return vpThetaUVector(x_R_y).getTheta();
}

double reprojection_rms_px(const std::vector<vpPoint>& points,
                           const std::vector<vpImagePoint>& pixels,
                           const vpHomogeneousMatrix& c_M_o, const vpCameraParameters& cam) {
  if (points.size() != pixels.size() || points.empty()) {
    throw std::invalid_argument("reprojection_rms_px: " + std::to_string(points.size()) +
                                " points for " + std::to_string(pixels.size()) + " pixels");
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    vpPoint p = points[k];
    p.project(c_M_o);
    double u = 0.0, v = 0.0;
    vpMeterPixelConversion::convertPoint(cam, p.get_x(), p.get_y(), u, v);
    const double du = u - pixels[k].get_u();
    const double dv = v - pixels[k].get_v();
    sum += du * du + dv * dv;
  }
  return std::sqrt(sum / static_cast<double>(points.size()));
}

TagPose estimate_tag_pose(const std::array<vpImagePoint, 4>& corners,
                          const vpCameraParameters& cam, double tag_size_m,
                          const vpHomogeneousMatrix* previous_c_M_t) {
  if (!(tag_size_m > 0.0) || !std::isfinite(tag_size_m)) {
    throw std::invalid_argument("estimate_tag_pose: tag_size_m = " + std::to_string(tag_size_m) +
                                ". Violated constraint: tag_size_m > 0");
  }
  check_camera_parameters(cam);
  for (const auto& c : corners) {
    if (!std::isfinite(c.get_u()) || !std::isfinite(c.get_v())) {
      throw std::runtime_error("estimate_tag_pose: non-finite corner");
    }
  }
  if (!convex_quad(corners)) {
    throw std::runtime_error("estimate_tag_pose: corners (" + std::to_string(corners[0].get_u()) +
                             ", " + std::to_string(corners[0].get_v()) +
                             ") ... do not form a convex quadrilateral: no pose");
  }

  const auto model = tag_corner_points(tag_size_m);
  std::vector<vpPoint> points(model.begin(), model.end());
  const std::vector<vpImagePoint> pixels(corners.begin(), corners.end());
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> normalized;
  vpPose pose;
  for (std::size_t k = 0; k < 4; ++k) {
    double x = 0.0, y = 0.0;
    vpPixelMeterConversion::convertPoint(cam, corners[k].get_u(), corners[k].get_v(), x, y);
    points[k].set_x(x);
    points[k].set_y(y);
    pose.addPoint(points[k]);
    object.emplace_back(points[k].get_oX(), points[k].get_oY(), 0.0);
    normalized.emplace_back(x, y);
  }

  // Both solutions of the planar ambiguity in closed form (OpenCV's IPPE for squares, on the
  // undistorted corners), each a starting point for vpPose's virtual visual servoing. IPPE is
  // near-optimal already, so the worse solution is refined only when it could be chosen.
  // (vpPose's Lagrange and Dementhon estimates cost 2 to 3x more and give no second solution;
  // Lagrange remains the fallback.)
  struct Init {
    vpHomogeneousMatrix M;
    double rms_px;
  };
  std::vector<Init> inits;
  try {
    // IPPE_SQUARE wants (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2): corners 3, 2, 1, 0.
    std::vector<cv::Point3d> square;
    std::vector<cv::Point2d> image;
    for (const std::size_t k : {3u, 2u, 1u, 0u}) {
      square.push_back(object[k]);
      image.push_back(normalized[k]);
    }
    std::vector<cv::Mat> rvecs, tvecs;
    cv::solvePnPGeneric(square, image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvecs, tvecs, false,
                        cv::SOLVEPNP_IPPE_SQUARE);
    for (std::size_t k = 0; k < rvecs.size(); ++k) {
      const vpTranslationVector t(tvecs[k].at<double>(0), tvecs[k].at<double>(1),
                                  tvecs[k].at<double>(2));
      const vpThetaUVector tu(rvecs[k].at<double>(0), rvecs[k].at<double>(1),
                              rvecs[k].at<double>(2));
      const vpHomogeneousMatrix M(t, tu);
      if (finite_pose(M) && M[2][3] > 0.0) {
        inits.push_back({M, reprojection_rms_px(points, pixels, M, cam)});
      }
    }
  } catch (const cv::Exception&) {
    // Degenerate for IPPE; fall back on vpPose's linear estimate below.
  }
  // IPPE's rotation comes back through Rodrigues, which fails at exactly pi (an exactly
  // fronto-parallel tag in ViSP's frame): a bad fit there calls in vpPose's linear estimate.
  const bool ippe_failed = inits.empty() || std::min_element(inits.begin(), inits.end(), [](const Init& a, const Init& b) {
                                              return a.rms_px < b.rms_px;
                                            })->rms_px > kMaxInitRmsPx;
  if (ippe_failed) {
    try {
      vpHomogeneousMatrix M;
      pose.computePose(vpPose::LAGRANGE, M);
      if (finite_pose(M) && M[2][3] > 0.0) {
        inits.push_back({M, reprojection_rms_px(points, pixels, M, cam)});
      }
    } catch (const vpException&) {
    }
  }
  std::sort(inits.begin(), inits.end(),
            [](const Init& a, const Init& b) { return a.rms_px < b.rms_px; });

  const auto refine = [&](vpHomogeneousMatrix M) -> std::optional<Candidate> {
    try {
      pose.computePose(vpPose::VIRTUAL_VS, M);
    } catch (const vpException&) {
      return std::nullopt;
    }
    if (!finite_pose(M) || M[2][3] <= 0.0) return std::nullopt;
    return Candidate{M, reprojection_rms_px(points, pixels, M, cam)};
  };
  const auto refine_or_keep = [&](const Init& init) {
    const auto c = refine(init.M);
    // VVS can wander off a poor start; never return worse than the start.
    return c && c->rms_px <= init.rms_px ? *c : Candidate{init.M, init.rms_px};
  };
  std::vector<Candidate> minima;
  for (std::size_t k = 0; k < inits.size(); ++k) {
    const bool contender =
        minima.empty() || previous_c_M_t != nullptr ||
        inits[k].rms_px <= kPreviousRmsRatio * minima[0].rms_px + kPreviousRmsSlackPx;
    // A non-contender is kept as IPPE gave it.
    const std::optional<Candidate> c =
        contender ? refine_or_keep(inits[k]) : Candidate{inits[k].M, inits[k].rms_px};
    bool merged = false;
    for (auto& m : minima) {
      if (same_minimum(m.c_M_t, c->c_M_t)) {
        if (c->rms_px < m.rms_px) m = *c;
        merged = true;
        break;
      }
    }
    if (!merged) minima.push_back(*c);
  }
  if (minima.empty()) {
    throw std::runtime_error("estimate_tag_pose: no pose for corners (" +
                             std::to_string(corners[0].get_u()) + ", " +
                             std::to_string(corners[0].get_v()) + ") ...: degenerate quad");
  }
  std::sort(minima.begin(), minima.end(),
            [](const Candidate& a, const Candidate& b) { return a.rms_px < b.rms_px; });

  std::size_t chosen = 0;
  if (previous_c_M_t != nullptr && minima.size() > 1) {
    const double limit = kPreviousRmsRatio * minima[0].rms_px + kPreviousRmsSlackPx;
    double best_distance = rotation_distance_rad(*previous_c_M_t, minima[0].c_M_t);
    for (std::size_t k = 1; k < minima.size(); ++k) {
      const double d = rotation_distance_rad(*previous_c_M_t, minima[k].c_M_t);
      if (minima[k].rms_px <= limit && d < best_distance) {
        best_distance = d;
        chosen = k;
      }
    }
  }

  TagPose result;
  result.c_M_t = minima[chosen].c_M_t;
  result.reprojection_rms_px = minima[chosen].rms_px;
  result.chosen_by_previous = chosen != 0;
  const std::size_t other = chosen == 0 ? 1 : 0;
  if (minima.size() > 1) {
    result.has_alternative = true;
    result.alternative_c_M_t = minima[other].c_M_t;
    result.alternative_reprojection_rms_px = minima[other].rms_px;
  }
  return result;
}

}  // namespace vbc::perception
