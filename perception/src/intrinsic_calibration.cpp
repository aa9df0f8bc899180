#include "vbc/perception/intrinsic_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <visp3/core/vpException.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/vision/vpCalibration.h>

namespace vbc::perception {
namespace {

vpCameraParameters make_camera(const Eigen::VectorXd& k, bool radial, double kdu) {
  vpCameraParameters cam;
  if (radial) {
    cam.initPersProjWithDistortion(k[0], k[1], k[2], k[3], k[4], kdu);
  } else {
    cam.initPersProjWithoutDistortion(k[0], k[1], k[2], k[3]);
  }
  return cam;
}

std::vector<cv::Point3f> object_points(const BoardView& view) {
  std::vector<cv::Point3f> out;
  for (const auto& p : view.points) {
    out.emplace_back(static_cast<float>(p.get_oX()), static_cast<float>(p.get_oY()),
                     static_cast<float>(p.get_oZ()));
  }
  return out;
}

std::vector<cv::Point2f> image_points(const BoardView& view) {
  std::vector<cv::Point2f> out;
  for (const auto& ip : view.image_points) {
    out.emplace_back(static_cast<float>(ip.get_u()), static_cast<float>(ip.get_v()));
  }
  return out;
}

// Standard deviations of the intrinsics by s^2 (J^T J)^-1, J by central differences over the
// intrinsics and a local twist of every view's pose.
void estimate_parameter_std(const std::vector<BoardView>& views, IntrinsicCalibrationResult& r,
                            bool radial) {
  const int nk = radial ? 5 : 4;
  const int np = nk + 6 * static_cast<int>(views.size());
  Eigen::VectorXd k(nk);
  k.head<4>() << r.cam.get_px(), r.cam.get_py(), r.cam.get_u0(), r.cam.get_v0();
  if (radial) k[4] = r.cam.get_kud();  // pinhole: 4 values (5 written past the end, found by ASan)
  const double kdu = radial ? r.cam.get_kdu() : 0.0;

  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(np, np);
  double ssr = 0;
  std::size_t n_res = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const auto base = reprojection_residuals(views[v], r.c_M_b[v], r.cam);
    for (double e : base) ssr += e * e;
    n_res += base.size();
    Eigen::MatrixXd jv = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(base.size()), np);
    for (int i = 0; i < nk; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(k[i]));
      Eigen::VectorXd kp = k, km = k;
      kp[i] += h;
      km[i] -= h;
      const auto rp = reprojection_residuals(views[v], r.c_M_b[v], make_camera(kp, radial, kdu));
      const auto rm = reprojection_residuals(views[v], r.c_M_b[v], make_camera(km, radial, kdu));
      for (std::size_t j = 0; j < base.size(); ++j) jv(static_cast<Eigen::Index>(j), i) = (rp[j] - rm[j]) / (2 * h);
    }
    for (int i = 0; i < 6; ++i) {
      constexpr double h = 1e-7;
      vpColVector twist(6, 0.0);
      twist[static_cast<unsigned>(i)] = h;
      const auto rp = reprojection_residuals(views[v], r.c_M_b[v] * vpExponentialMap::direct(twist, 1.0), r.cam);
      twist[static_cast<unsigned>(i)] = -h;
      const auto rm = reprojection_residuals(views[v], r.c_M_b[v] * vpExponentialMap::direct(twist, 1.0), r.cam);
      const int col = nk + 6 * static_cast<int>(v) + i;
      for (std::size_t j = 0; j < base.size(); ++j) jv(static_cast<Eigen::Index>(j), col) = (rp[j] - rm[j]) / (2 * h);
    }
    jtj.noalias() += jv.transpose() * jv;
  }
  const double dof = static_cast<double>(n_res) - np;
  const double s2 = dof > 0 ? ssr / dof : 0.0;
  const Eigen::MatrixXd cov = jtj.completeOrthogonalDecomposition().pseudoInverse() * s2;
  r.px_std = std::sqrt(std::max(0.0, cov(0, 0)));
  r.py_std = std::sqrt(std::max(0.0, cov(1, 1)));
  r.u0_std = std::sqrt(std::max(0.0, cov(2, 2)));
  r.v0_std = std::sqrt(std::max(0.0, cov(3, 3)));
  if (radial) r.kud_std = std::sqrt(std::max(0.0, cov(4, 4)));
  // A rank-deficient J^T J (focal length and distance confounded) shows as infinite spread.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jtj);
  const auto& sv = svd.singularValues();
  if (sv(sv.size() - 1) <= 1e-12 * sv(0)) r.px_std = r.py_std = INFINITY;
}

// Largest angle between the board normals of two views, degrees.
double normal_spread_deg(const std::vector<vpHomogeneousMatrix>& c_M_b) {
  double spread = 0;
  for (std::size_t i = 0; i < c_M_b.size(); ++i) {
    for (std::size_t j = i + 1; j < c_M_b.size(); ++j) {
      const vpColVector ni = c_M_b[i].getRotationMatrix().getCol(2);
      const vpColVector nj = c_M_b[j].getRotationMatrix().getCol(2);
      const double c = std::clamp(vpColVector::dotProd(ni, nj), -1.0, 1.0);
      spread = std::max(spread, vpMath::deg(std::acos(c)));
    }
  }
  return spread;
}

}  // namespace

void IntrinsicCalibrationConfig::validate() const {
  auto fail = [](const char* field, double value, const char* rule) {
    std::ostringstream msg;
    msg << "IntrinsicCalibrationConfig::" << field << " = " << value
        << ". Violated constraint: " << rule;
    throw std::invalid_argument(msg.str());
  };
  if (min_views < 3) fail("min_views", min_views, "min_views >= 3");
  if (min_points_per_view < 6) fail("min_points_per_view", min_points_per_view, "min_points_per_view >= 6");
  if (!(max_relative_focal_std > 0)) fail("max_relative_focal_std", max_relative_focal_std, "max_relative_focal_std > 0");
  if (!(min_normal_spread_deg >= 0)) fail("min_normal_spread_deg", min_normal_spread_deg, "min_normal_spread_deg >= 0");
}

std::vector<double> reprojection_residuals(const BoardView& view, const vpHomogeneousMatrix& c_M_b,
                                           const vpCameraParameters& cam) {
  std::vector<double> res;
  res.reserve(2 * view.size());
  for (std::size_t i = 0; i < view.size(); ++i) {
    vpPoint p = view.points[i];
    p.changeFrame(c_M_b);
    p.projection();
    double u = 0, v = 0;
    vpMeterPixelConversion::convertPoint(cam, p.get_x(), p.get_y(), u, v);
    res.push_back(u - view.image_points[i].get_u());
    res.push_back(v - view.image_points[i].get_v());
  }
  return res;
}

IntrinsicCalibrationResult calibrate_intrinsics(const std::vector<BoardView>& views,
                                                unsigned image_width, unsigned image_height,
                                                const IntrinsicCalibrationConfig& config) {
  config.validate();
  std::vector<BoardView> usable;
  for (const auto& v : views) {
    if (static_cast<int>(v.size()) >= config.min_points_per_view) usable.push_back(v);
  }
  if (static_cast<int>(usable.size()) < config.min_views) {
    throw std::runtime_error("too few usable views of the board: " + std::to_string(usable.size()) +
                             ", at least " + std::to_string(config.min_views) +
                             " needed; add images of the board at different angles");
  }
  if (usable.size() != views.size()) {
    throw std::invalid_argument("calibrate_intrinsics: every view needs at least " +
                                std::to_string(config.min_points_per_view) +
                                " points; filter views before calling");
  }
  const bool radial = config.distortion == DistortionModel::kRadial;

  // Starting point: the closed-form estimate from the views' homographies.
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto& v : views) {
    obj.push_back(object_points(v));
    img.push_back(image_points(v));
  }
  const cv::Mat k0 = cv::initCameraMatrix2D(obj, img, cv::Size(static_cast<int>(image_width),
                                                              static_cast<int>(image_height)));
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(k0.at<double>(0, 0), k0.at<double>(1, 1), k0.at<double>(0, 2),
                                    k0.at<double>(1, 2));
  if (!std::isfinite(cam.get_px()) || cam.get_px() <= 0) {
    throw std::runtime_error("the board views are degenerate (no focal length fits them); "
                             "take images with the board tilted 20 to 45 degrees in several directions");
  }

  // Parallel views leave the focal length free (and ViSP's VVS wandering for thousands of
  // iterations): refuse them up front, from each view's pose under nominal intrinsics (the
  // closed-form estimate is itself meaningless for such views). A fronto-parallel view's
  // homography is a similarity, whose pose faces the camera under any focal length.
  const double f_nominal = std::max(image_width, image_height);
  const cv::Matx33d k_nominal(f_nominal, 0, image_width / 2.0, 0, f_nominal, image_height / 2.0, 0, 0, 1);
  std::vector<vpHomogeneousMatrix> c_M_b0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    cv::Mat rvec, tvec;
    cv::solvePnP(obj[i], img[i], k_nominal, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE);
    c_M_b0.emplace_back(vpTranslationVector(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)),
                        vpThetaUVector(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)));
  }
  const double spread = normal_spread_deg(c_M_b0);
  if (spread < config.min_normal_spread_deg) {
    std::ostringstream msg;
    msg << "the board views are degenerate: all board normals lie within " << spread
        << " degrees of each other (nearly fronto-parallel or parallel views); take images with "
        << "the board tilted 20 to 45 degrees in several directions";
    throw std::runtime_error(msg.str());
  }

  std::vector<vpCalibration> table(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    table[i].init();
    table[i].clearPoint();
    for (std::size_t j = 0; j < views[i].size(); ++j) {
      vpImagePoint ip = views[i].image_points[j];
      const auto& p = views[i].points[j];
      table[i].addPoint(p.get_oX(), p.get_oY(), p.get_oZ(), ip);
    }
  }
  double global_error = 0;
  // ViSP's default gain (0.25) takes ~10x more Gauss-Newton iterations than needed from the
  // closed-form start; a full step converges in a few.
  const double default_gain = vpCalibration::getLambda();
  vpCalibration::setLambda(1.0);
  struct RestoreGain {
    double gain;
    ~RestoreGain() { vpCalibration::setLambda(gain); }
  } restore{default_gain};
  try {
    const auto method = radial ? vpCalibration::CALIB_VIRTUAL_VS_DIST : vpCalibration::CALIB_VIRTUAL_VS;
    if (vpCalibration::computeCalibrationMulti(method, table, cam, global_error, false) != 0) {
      throw std::runtime_error("the calibration did not converge; check the board spec against the images "
                               "and add views with the board tilted 20 to 45 degrees");
    }
  } catch (const vpException& e) {
    throw std::runtime_error(std::string("the calibration did not converge (") + e.getStringMessage() +
                             "); check the board spec against the images and add tilted views");
  }

  IntrinsicCalibrationResult r;
  r.cam = cam;
  double ssr = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    r.c_M_b.push_back(radial ? table[i].cMo_dist : table[i].cMo);
    const auto res = reprojection_residuals(views[i], r.c_M_b.back(), cam);
    const double s = std::inner_product(res.begin(), res.end(), res.begin(), 0.0);
    ssr += s;
    r.point_count += views[i].size();
    r.view_rms_px.push_back(std::sqrt(s / static_cast<double>(views[i].size())));
  }
  r.reprojection_rms_px = std::sqrt(ssr / static_cast<double>(r.point_count));
  estimate_parameter_std(views, r, radial);
  if (!(r.px_std <= config.max_relative_focal_std * cam.get_px()) ||
      !(r.py_std <= config.max_relative_focal_std * cam.get_py())) {
    std::ostringstream msg;
    msg << "the board views are degenerate: the focal length is undetermined (px = " << cam.get_px()
        << " +/- " << r.px_std << "); take images with the board tilted 20 to 45 degrees in "
        << "several directions, not only facing the camera";
    throw std::runtime_error(msg.str());
  }
  return r;
}

OpenCvCalibration calibrate_intrinsics_opencv(const std::vector<BoardView>& views,
                                              unsigned image_width, unsigned image_height,
                                              DistortionModel model,
                                              const vpCameraParameters& initial) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto& v : views) {
    obj.push_back(object_points(v));
    img.push_back(image_points(v));
  }
  cv::Mat k = (cv::Mat_<double>(3, 3) << initial.get_px(), 0, initial.get_u0(), 0,
               initial.get_py(), initial.get_v0(), 0, 0, 1);
  cv::Mat dist = cv::Mat::zeros(5, 1, CV_64F);
  int flags = cv::CALIB_USE_INTRINSIC_GUESS;
  if (model == DistortionModel::kNone) {
    flags |= cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3;
  }
  std::vector<cv::Mat> rvecs, tvecs;
  OpenCvCalibration out;
  out.reprojection_rms_px = cv::calibrateCamera(
      obj, img, cv::Size(static_cast<int>(image_width), static_cast<int>(image_height)), k, dist,
      rvecs, tvecs, flags);
  out.camera_matrix = cv::Matx33d(k);
  for (int i = 0; i < 5; ++i) out.distortion[i] = dist.at<double>(i);
  return out;
}

}  // namespace vbc::perception
