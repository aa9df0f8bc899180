#pragma once
/// @file
/// The LibTorch eager twin of PolicyModel, for parity tests and side-by-side benchmarks only
/// (the deployment path is OpenCV DNN). No LibTorch type leaks: a private Impl.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/policy/model_info.hpp"

namespace vbc::policy::internal {

class TorchReference {
 public:
  /// The network of `<model_dir>/checkpoint.pt`, in evaluation mode.
  static TorchReference load(const std::filesystem::path& model_dir);
  /// A freshly initialised network (torch::manual_seed(seed)), `threads` LibTorch threads.
  TorchReference(Arch arch, int input_size, const std::vector<HeadSpec>& heads,
                 std::uint64_t seed, int threads);
  TorchReference(TorchReference&&) noexcept;
  ~TorchReference();

  /// Softmax outputs per head (N x K_h CV_32F) on normalised planar input, eval mode.
  std::vector<cv::Mat> predict_planar(const std::vector<float>& planar, int count);
  /// One optimiser step (Adam, lr 1e-3) on a batch with labels per head; returns the loss.
  double train_step(const std::vector<float>& planar, int count,
                    const std::vector<std::vector<int>>& labels);
  std::size_t parameter_count() const;
  /// Writes model.onnx + model.json of the current weights (margin 0, the given norm).
  void export_model(const std::filesystem::path& dir, const Normalisation& norm);

 private:
  struct Impl;
  explicit TorchReference(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbc::policy::internal
