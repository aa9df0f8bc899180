#pragma once
/// @file
/// The deployed policy: `model.onnx` run by OpenCV DNN (cv::dnn::readNetFromONNX), with the
/// preprocessing of `model.json`. This is what the app calls every tick: load once, then
/// predict() per-head class probabilities for a batch of object crops.

#include <filesystem>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/policy/model_info.hpp"

namespace vbc::policy {

class PolicyModel {
 public:
  /// Reads `<dir>/model.json` and `<dir>/model.onnx`.
  /// @throws std::runtime_error naming the directory when either is missing or malformed.
  static PolicyModel load(const std::filesystem::path& dir);

  PolicyModel(PolicyModel&&) noexcept;
  PolicyModel& operator=(PolicyModel&&) noexcept;
  ~PolicyModel();

  const ModelInfo& info() const;

  /// The model's input for an object at `roi_px` in `frame_bgr`: the square crop with the
  /// model's margin, resized to its input size (crop_to_input()).
  cv::Mat crop(const cv::Mat& frame_bgr, const cv::Rect& roi_px) const;
  /// The pixels of a `frame_size` frame that crop() reads for `roi_px`: its square region
  /// inside the frame, or the nearest pixel when the region lies wholly outside.
  cv::Rect crop_source(const cv::Size& frame_size, const cv::Rect& roi_px) const;

  /// Per-head probabilities for `crops` (BGR or grey 8-bit; converted to the model's
  /// channels and resized to its input size where they differ; callers warn once when the
  /// channels differ, see ModelInfo::channels):
  /// element h is an N x K_h CV_32F matrix whose rows sum to 1, in the order of info().heads.
  /// @throws std::invalid_argument for an empty or non-8-bit crop.
  std::vector<cv::Mat> predict(const std::vector<cv::Mat>& crops);

  /// Runs on already normalised planar input (N x C x S x S floats), for parity checks.
  std::vector<cv::Mat> predict_planar(const std::vector<float>& planar, int count);

 private:
  struct Impl;
  explicit PolicyModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbc::policy
