#include "vbc/perception/extrinsic_calibration.hpp"

#include <stdexcept>

namespace vbc::perception {

ExtrinsicCalibrationResult calibrate_extrinsics(const std::vector<vpHomogeneousMatrix>& s_M_w) {
  if (s_M_w.empty()) throw std::runtime_error("no image shows the world reference");
  // Average camera poses in the world frame, so the spread reads as camera position and
  // orientation jitter.
  std::vector<vpHomogeneousMatrix> w_M_s;
  for (const auto& m : s_M_w) w_M_s.push_back(m.inverse());
  ExtrinsicCalibrationResult r;
  // A fixed camera: images more than 1 cm or 1 degree from the others never agree.
  OutlierGates gates;
  gates.max_translation_m = 0.01;
  gates.max_rotation_rad = 0.0175;
  r.statistics = robust_mean_pose(w_M_s, gates);
  if (2 * r.statistics.inlier_count < w_M_s.size()) {
    throw std::runtime_error("the camera poses of the images disagree: only " +
                             std::to_string(r.statistics.inlier_count) + " of " +
                             std::to_string(w_M_s.size()) +
                             " agree; did the camera or the reference move between images?");
  }
  r.w_M_s = r.statistics.mean;
  return r;
}

}  // namespace vbc::perception
