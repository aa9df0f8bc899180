#pragma once
/// @file
/// Classical reference classifiers on raw pixels, the yardstick of every CNN accuracy figure:
/// the nearest class mean (Euclidean), and a support-vector machine with an RBF kernel
/// (OpenCV's cv::ml::SVM). Both see each image as one vector of its pixels scaled to [0, 1],
/// at the data's own size (at most `max_side` a side) and channels.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/policy/dataset.hpp"
#include "vbc/policy/evaluation.hpp"

namespace vbc::policy {

struct BaselineConfig {
  /// Images larger than this are shrunk (area interpolation) to max_side x max_side.
  int max_side = 32;
  double svm_c = 10.0;   ///< soft-margin penalty (Fashion-MNIST's published best RBF setting)
  /// RBF width; 0 = 1 / (features * variance of the training pixels), scikit-learn's "scale".
  double svm_gamma = 0.0;
  /// Fit the SVM on at most this many training samples (a class-stratified, seeded subset:
  /// its cost grows with the square of the samples); 0 = all.
  std::size_t svm_max_train = 0;
  std::uint64_t seed = 1;  ///< of that subset
  double roi_margin = 0.15;  ///< crop margin around ROIs (episode data sets; the CNN's default)
  int threads = 0;         ///< decoding threads; 0 = all
};

/// One baseline's result on one head.
struct BaselineResult {
  std::string classifier;   ///< "nearest_class_mean" or "svm_rbf"
  HeadReport report;        ///< on the test samples
  std::size_t train_samples = 0;
  double fit_seconds = 0.0;
  double predict_seconds = 0.0;
  double gamma = 0.0;       ///< svm_rbf: the RBF width used
};

/// Nearest class mean: each class is the mean of its training vectors; a sample takes the
/// class of the nearest mean.
class NearestClassMean {
 public:
  /// `features`: N x D CV_32F; `labels`: N class indices in [0, classes) (-1 skipped).
  /// @throws std::invalid_argument for mismatched sizes or no labelled sample.
  void fit(const cv::Mat& features, const std::vector<int>& labels, int classes);
  /// The class of each row (-1 for a class absent from training can never win).
  std::vector<int> predict(const cv::Mat& features) const;
  const cv::Mat& means() const { return means_; }

 private:
  cv::Mat means_;             ///< classes x D
  std::vector<bool> present_;
};

/// An RBF support-vector machine (cv::ml::SVM, C_SVC, one-against-one).
class RbfSvm {
 public:
  RbfSvm(double c, double gamma);
  ~RbfSvm();
  RbfSvm(RbfSvm&&) noexcept;
  RbfSvm& operator=(RbfSvm&&) noexcept;
  /// `gamma` 0 resolves to 1 / (D * variance of `features`). Samples labelled -1 are skipped.
  /// @throws std::invalid_argument for mismatched sizes or fewer than two classes present.
  void fit(const cv::Mat& features, const std::vector<int>& labels);
  std::vector<int> predict(const cv::Mat& features) const;
  double gamma() const { return gamma_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double c_, gamma_;
};

/// Raw-pixel vectors of images (8-bit, all of one size and channel count): N x (rows * cols *
/// channels) CV_32F in [0, 1].
cv::Mat raw_pixel_features(const std::vector<cv::Mat>& images);

/// Called with (stage, done, total) while decoding ("decode train", "decode test") and
/// fitting ("nearest_class_mean", "svm_rbf"); may be empty.
using BaselineProgress = std::function<void(const std::string&, std::size_t, std::size_t)>;

/// Fits both baselines on `train.samples[train_indices]` and scores them on every sample of
/// `test`, per head the two share (class names must match).
/// @throws std::runtime_error for no shared head or a head whose class names differ.
std::vector<BaselineResult> run_baselines(const Dataset& train, const std::vector<std::size_t>& train_indices,
                                          const Dataset& test, const BaselineConfig& cfg,
                                          const BaselineProgress& progress = {});

}  // namespace vbc::policy
