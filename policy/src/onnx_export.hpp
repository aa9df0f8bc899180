#pragma once
// ONNX graph of a policy network, built from its weights with libonnx's protobuf classes
// (LibTorch's C++ API has no ONNX exporter). No LibTorch type here: the trainer hands over
// plain float arrays.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vbc/policy/model_info.hpp"

namespace vbc::policy::detail {

/// One parameter or buffer: shape and row-major data.
struct WeightArray {
  std::vector<std::int64_t> shape;
  std::vector<float> data;
};

/// Weights by the LibTorch module's names: paper conv1.weight, conv1.bias, conv2.*, fc.*;
/// fast conv{1..4}.weight, bn{1..4}.{weight,bias,running_mean,running_var}; every head
/// head_<name>.weight and head_<name>.bias.
using Weights = std::map<std::string, WeightArray>;

/// Batch-normalisation epsilon of the fast preset (LibTorch's default).
inline constexpr float kBatchNormEpsilon = 1e-5F;

/// Serialised ONNX model (opset 11, input "input" [N,C,S,S] (C = info.channels), one Softmax output per head
/// named after it), validated with onnx::checker::check_model.
/// @throws std::runtime_error for missing or misshapen weights or a checker failure.
std::string build_onnx(const ModelInfo& info, const Weights& weights);

}  // namespace vbc::policy::detail
