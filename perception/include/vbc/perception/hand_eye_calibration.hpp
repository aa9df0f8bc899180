#pragma once
/// @file
/// Hand-eye calibration (vpHandEyeCalibration): the wrist camera in the flange frame (e_M_c,
/// eye-in-hand), or a fixed camera in the arm base frame (b_M_s, eye-to-hand, a board on the
/// flange), from stations of flange pose and board pose.

#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>

namespace vbc::perception {

/// One station: where the flange was and where the camera saw the board.
struct HandEyeStation {
  vpHomogeneousMatrix b_M_e;  ///< flange in the arm base, from the arm
  vpHomogeneousMatrix c_M_t;  ///< board (or tag) in the camera, from the image
};

enum class HandEyeSetup {
  kEyeInHand,  ///< camera on the flange, board fixed: solves e_M_c
  kEyeToHand,  ///< camera fixed, board on the flange: solves b_M_s (c = s)
};

struct HandEyeResult {
  /// e_M_c (eye-in-hand) or b_M_s (eye-to-hand).
  vpHomogeneousMatrix solution;
  /// The other constant of the loop: b_M_t (eye-in-hand) or e_M_t (eye-to-hand), averaged.
  vpHomogeneousMatrix board_pose;
  /// Per station, how far the loop closes: distance of that station's board pose from the
  /// average (translation m, rotation rad).
  std::vector<double> translation_residual_m;
  std::vector<double> rotation_residual_rad;
  double translation_rms_m = 0;
  double rotation_rms_rad = 0;
};

/// @throws std::runtime_error for fewer than 3 stations, stations whose relative rotations
/// are too small or about one axis only (degenerate), or a failed solve.
HandEyeResult calibrate_hand_eye(const std::vector<HandEyeStation>& stations, HandEyeSetup setup);

}  // namespace vbc::perception
