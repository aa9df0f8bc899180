#include "vbc/perception/hand_eye_calibration.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include <visp3/core/vpException.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/vision/vpHandEyeCalibration.h>

#include "vbc/common/silence_stdout.hpp"
#include "vbc/perception/pose_statistics.hpp"

namespace vbc::perception {
namespace {

// The relative motions must rotate about at least two distinct axes by a useful angle, or the
// rotation of the solution is undetermined.
void check_motion_diversity(const std::vector<vpHomogeneousMatrix>& a) {
  constexpr double kMinAngle = 0.087;  // 5 degrees
  std::vector<vpColVector> axes;
  for (std::size_t i = 1; i < a.size(); ++i) {
    const vpThetaUVector tu((a[0].inverse() * a[i]).getRotationMatrix());
    if (tu.getTheta() < kMinAngle) continue;
    axes.push_back(vpColVector(tu.getU()).normalize());
  }
  for (std::size_t i = 0; i < axes.size(); ++i) {
    for (std::size_t j = i + 1; j < axes.size(); ++j) {
      if (std::abs(vpColVector::dotProd(axes[i], axes[j])) < std::cos(0.26)) return;  // > 15 deg apart
    }
  }
  throw std::runtime_error(
      "hand-eye stations are degenerate: the flange must rotate by more than 5 degrees about at "
      "least two axes at least 15 degrees apart; add stations with varied wrist orientations");
}

}  // namespace

HandEyeResult calibrate_hand_eye(const std::vector<HandEyeStation>& stations, HandEyeSetup setup) {
  if (stations.size() < 3) {
    throw std::runtime_error("hand-eye calibration needs at least 3 stations, got " +
                             std::to_string(stations.size()));
  }
  // Both setups are A_i X B_i = const: eye-in-hand A = b_M_e, X = e_M_c, B = c_M_t;
  // eye-to-hand A = e_M_b, X = b_M_s, B = s_M_t.
  std::vector<vpHomogeneousMatrix> a, b;
  for (const auto& s : stations) {
    a.push_back(setup == HandEyeSetup::kEyeInHand ? s.b_M_e : s.b_M_e.inverse());
    b.push_back(s.c_M_t);
  }
  check_motion_diversity(a);
  HandEyeResult r;
  int status = -1;
  try {
    common::SilenceStdout quiet;  // calibrate() prints its working to stdout (notes/visp.md section 6)
    status = vpHandEyeCalibration::calibrate(b, a, r.solution);
  } catch (const vpException& e) {
    throw std::runtime_error("hand-eye calibration failed: " + e.getStringMessage());
  }
  if (status != 0) throw std::runtime_error("hand-eye calibration failed (ViSP status " + std::to_string(status) + ")");

  std::vector<vpHomogeneousMatrix> loop;
  for (std::size_t i = 0; i < a.size(); ++i) loop.push_back(a[i] * r.solution * b[i]);
  OutlierGates keep_all;  // a plain mean: every station counts
  keep_all.min_translation_m = keep_all.min_rotation_rad = INFINITY;
  const auto stats = robust_mean_pose(loop, keep_all);
  r.board_pose = stats.mean;
  r.translation_residual_m = stats.translation_error_m;
  r.rotation_residual_rad = stats.rotation_error_rad;
  r.translation_rms_m = stats.translation_std_m;
  r.rotation_rms_rad = stats.rotation_std_rad;
  return r;
}

}  // namespace vbc::perception
