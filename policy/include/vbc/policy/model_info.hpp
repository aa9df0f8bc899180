#pragma once
/// @file
/// `model.json`: everything inference needs besides the ONNX graph (architecture, input
/// size, ROI margin, normalisation, class names per head), plus the training summary.

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/policy/dataset.hpp"
#include "vbc/policy/policy_config.hpp"
#include "vbc/policy/preprocess.hpp"

namespace vbc::policy {

struct ModelInfo {
  Arch arch = Arch::kFast;
  int input_size = 96;
  /// Input planes: 3 (RGB, the default and the paper preset's) or 1 (grey: a fast model
  /// trained on grey images). Inference converts other inputs (model.json "channels").
  int channels = 3;
  double roi_margin = 0.15;
  /// The region its training crops framed (DatasetInfo::roi): "object_window" or
  /// "object_box"; users of the model cut the same (model.json "roi", default object_box).
  std::string roi = "object_box";
  Normalisation norm;
  std::vector<HeadSpec> heads;  ///< in the order of the network's outputs
  int epochs_trained = 0;
  /// Validation accuracy per head after the last epoch (empty without a validation split).
  std::vector<double> val_accuracy;
  /// The action head names the phase this many seconds ahead of the frame (trained with
  /// PolicyConfig::action_lookahead_s; model.json "training", or "recipe" of the bundled
  /// model's script): a phase the head names at t begins at about t + this.
  double action_lookahead_s = 0.0;
  /// A second model directory, relative to this one, whose action head the learned policy
  /// reads instead of this model's, on that model's own window (model.json "action_model";
  /// empty: this model's). The object head wants a tight window around the object; the
  /// action head a tall one that holds the approaching gripper and the lift.
  std::string action_model;
};

/// Reads `<dir>/model.json`. @throws std::runtime_error "model directory 'x' has no
/// model.json" or naming the bad field.
ModelInfo read_model_info(const std::filesystem::path& dir);
/// The JSON text of model.json.
std::string model_info_json(const ModelInfo& info);

/// Parameters of a network: the paper preset has 9*C*32+32 + 9*32*64+64 +
/// (input/4)^2*64*128+128 + sum_h (128*K_h+K_h), i.e. 545,098 at 32x32 RGB (C = 3) with one
/// 10-class head.
std::size_t parameter_count(Arch arch, int input_size, const std::vector<int>& head_classes,
                            int channels = 3);

}  // namespace vbc::policy
