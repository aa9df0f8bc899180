// Calibration time for 20 images of a 6x8 tag board (BENCHMARKS.md "## calibration"): board
// detection per image, then vbc's intrinsic calibration against OpenCV's calibrateCamera on the
// same correspondences, with and without radial distortion.

#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>

#include "support/planar_render.hpp"
#include "vbc/perception/calibration_board.hpp"
#include "vbc/perception/intrinsic_calibration.hpp"
#include "vbc/perception/tag_detector.hpp"

namespace {

using namespace vbc::perception;

constexpr unsigned kWidth = 640, kHeight = 480;

BoardSpec board() {
  BoardSpec spec;
  spec.rows = 6;
  spec.cols = 8;
  spec.tag_size_m = 0.03;
  spec.spacing_m = 0.009;
  return spec;
}

vpCameraParameters camera() {
  vpCameraParameters cam;
  cam.initPersProjWithDistortion(600, 604, 322.5, 236, -0.1, 0.1);
  return cam;
}

const std::vector<vpImage<unsigned char>>& images() {
  static const std::vector<vpImage<unsigned char>> out = [] {
    const auto spec = board();
    const auto print = render_board(spec, 200);
    std::mt19937 rng(20);
    std::uniform_real_distribution<double> tilt(-0.6, 0.6), dist(0.42, 0.52);
    const double cx = 3.5 * spec.pitch_m(), cy = -2.5 * spec.pitch_m();
    std::vector<vpImage<unsigned char>> v;
    for (int i = 0; i < 20; ++i) {
      const vpHomogeneousMatrix c_M_b = vpHomogeneousMatrix(0, 0, dist(rng), 0, 0, 0) *
                                        vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
                                        vpHomogeneousMatrix(0, 0, 0, tilt(rng), tilt(rng), 0.1 * i) *
                                        vpHomogeneousMatrix(-cx, -cy, 0, 0, 0, 0);
      v.push_back(vbc::test::render_plane(print.image, print.px_per_m, print.origin_px, c_M_b, camera(), kWidth, kHeight));
    }
    return v;
  }();
  return out;
}

const std::vector<BoardView>& views() {
  static const std::vector<BoardView> out = [] {
    TagDetector detector;
    std::vector<BoardView> v;
    for (const auto& image : images()) {
      if (auto view = detect_board(board(), image, &detector, 8)) v.push_back(*view);
    }
    return v;
  }();
  return out;
}

void BM_DetectBoard20Images(benchmark::State& state) {
  TagDetector detector;
  const auto spec = board();
  for (auto _ : state) {
    for (const auto& image : images()) benchmark::DoNotOptimize(detect_board(spec, image, &detector, 8));
  }
}

void BM_VbcCalibrate(benchmark::State& state) {
  IntrinsicCalibrationConfig config;
  config.distortion = state.range(0) ? DistortionModel::kRadial : DistortionModel::kNone;
  double rms = 0;
  for (auto _ : state) rms = calibrate_intrinsics(views(), kWidth, kHeight, config).reprojection_rms_px;
  state.counters["views"] = static_cast<double>(views().size());
  state.counters["rms_px"] = rms;
}

void BM_OpenCvCalibrateCamera(benchmark::State& state) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto& v : views()) {
    obj.emplace_back();
    img.emplace_back();
    for (std::size_t k = 0; k < v.size(); ++k) {
      obj.back().emplace_back(v.points[k].get_oX(), v.points[k].get_oY(), 0.f);
      img.back().emplace_back(v.image_points[k].get_u(), v.image_points[k].get_v());
    }
  }
  const int flags = state.range(0) ? (cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3)
                                   : (cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3);
  double rms = 0;
  for (auto _ : state) {
    cv::Mat k, d;
    std::vector<cv::Mat> r, t;
    rms = cv::calibrateCamera(obj, img, cv::Size(kWidth, kHeight), k, d, r, t, flags);
  }
  state.counters["rms_px"] = rms;
}

BENCHMARK(BM_DetectBoard20Images)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VbcCalibrate)->Arg(0)->Arg(1)->ArgName("radial")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvCalibrateCamera)->Arg(0)->Arg(1)->ArgName("radial")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
