#pragma once
// The LibTorch networks of both presets and their checkpoint file. Private: only torch_net.cpp,
// trainer.cpp and torch_reference code include LibTorch.

#include <torch/torch.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "onnx_export.hpp"
#include "vbc/policy/model_info.hpp"

namespace vbc::policy::detail {

/// paper: conv1 (3->32) ReLU max-pool, conv2 (32->64) ReLU max-pool, flatten, fc (->128) ReLU;
/// fast: 4 x [conv3x3 (no bias) -> batch norm -> ReLU], max-pool after the first three,
/// global average pooling. Both end in one linear head per HeadSpec (logits).
struct PolicyNetImpl : torch::nn::Module {
  /// `channels`: 1 (grey) or 3 (RGB) input planes.
  PolicyNetImpl(Arch arch, int input_size, const std::vector<HeadSpec>& heads, int channels = 3);
  /// Logits per head.
  std::vector<torch::Tensor> forward(torch::Tensor x);

  Arch arch;
  int input_size;
  std::vector<HeadSpec> head_specs;
  std::vector<torch::nn::Conv2d> convs;
  std::vector<torch::nn::BatchNorm2d> bns;
  torch::nn::Linear fc{nullptr};
  std::vector<torch::nn::Linear> heads;
  /// When set, batch norm in training mode (data-parallel training: over every rank's batch).
  std::function<torch::Tensor(const torch::Tensor&, torch::nn::BatchNorm2dImpl&)> train_batch_norm;
};
TORCH_MODULE(PolicyNet);

/// Parameters and buffers as plain arrays, by module name (for the ONNX builder).
Weights extract_weights(PolicyNet& net);
/// Number of trainable scalars.
std::size_t count_parameters(PolicyNet& net);

/// Writes the checkpoint atomically: network, optimiser state (when given) and `state_json`
/// (training state; its "model" member is model.json's text).
void save_checkpoint(const std::filesystem::path& file, PolicyNet& net,
                     torch::optim::Optimizer* optimizer, const std::string& state_json);
/// The state JSON of a checkpoint. @throws std::runtime_error naming the file.
std::string read_checkpoint_state(const std::filesystem::path& file);
/// Loads network (and optimiser) tensors of a checkpoint into already built objects.
void load_checkpoint(const std::filesystem::path& file, PolicyNet& net,
                     torch::optim::Optimizer* optimizer);
/// The ModelInfo stored in a checkpoint's state.
ModelInfo checkpoint_model_info(const std::string& state_json, const std::string& where);

/// Serialised ONNX of `net` with `info`'s preprocessing (build_onnx on extract_weights).
std::string export_onnx(PolicyNet& net, const ModelInfo& info);

}  // namespace vbc::policy::detail
