#pragma once
/// @file
/// Servo error curves of one closed-loop episode as a PNG (drawn with OpenCV), and the summary
/// statistics of grasp alignment errors over many episodes: the diagnostics of the
/// visual-servo expert (`vbc sim --policy expert --plots DIR`).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "vbc/control/phase.hpp"

namespace vbc::app {

/// One control tick of an episode.
struct ServoTraceSample {
  double t = 0.0;                                    ///< [s] since the episode start
  control::Phase phase = control::Phase::kApproach;  ///< phase pursued
  bool servoing = false;        ///< the visual servo ran (the errors below are meaningful)
  double feature_error = 0.0;   ///< sum of squared feature errors
  double position_error = 0.0;  ///< [m]
  double rotation_error = 0.0;  ///< [rad]
};

/// Draws three stacked panels against time: log10 of the feature error, the position error
/// [mm] and the rotation error [deg], with the phases as shaded, labelled bands. Ticks without
/// servoing leave gaps. An empty trace gives the axes alone.
cv::Mat draw_servo_plot(const std::vector<ServoTraceSample>& trace, const std::string& title,
                        cv::Size size = cv::Size(960, 720));

/// draw_servo_plot() written to `png` whole or not at all (temporary sibling, then rename).
/// @throws std::runtime_error when the image cannot be written.
void write_servo_plot(const std::filesystem::path& png, const std::vector<ServoTraceSample>& trace,
                      const std::string& title);

/// Summary of a sample of non-negative errors.
struct ErrorSummary {
  std::size_t count = 0;
  double mean = 0.0;
  double median = 0.0;
  double p95 = 0.0;  ///< 95th percentile (nearest rank)
  double max = 0.0;
};

/// Count, mean, median, 95th percentile and maximum of `values` (all zero when empty).
ErrorSummary summarize(std::vector<double> values);

}  // namespace vbc::app
