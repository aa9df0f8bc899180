#pragma once
// PNG figures of a training run, drawn with OpenCV (no plotting library on the target).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/policy/evaluation.hpp"
#include "vbc/policy/trainer.hpp"

namespace vbc::policy::detail {

/// Two panels: training and validation loss; training and validation accuracy per head.
cv::Mat plot_learning_curves(const std::vector<EpochMetrics>& history,
                             const std::vector<std::string>& head_names);
/// Row-normalised confusion matrix (true class down, predicted across) with the counts.
cv::Mat plot_confusion(const HeadReport& report);

}  // namespace vbc::policy::detail
