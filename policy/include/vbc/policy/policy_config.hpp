#pragma once
/// @file
/// The one configuration of the policy component: model preset and input, preprocessing,
/// augmentation and training. Every field has a documented default; validate() names the
/// field, its value and the rule it breaks.

#include <cstddef>
#include <cstdint>
#include <string>

namespace vbc::policy {

/// The network family.
enum class Arch {
  kFast,   ///< default: small input, batch normalisation, global average pooling, cross-entropy
  kPaper,  ///< the reference: 2 conv + max-pool, flatten, dense 128, softmax, MSE on one-hot
};

/// "fast" or "paper".
std::string arch_name(Arch arch);
/// @throws std::invalid_argument for a name that is not "fast" or "paper".
Arch parse_arch(const std::string& name);

/// Random training-time augmentation of the (already cropped and resized) input.
struct AugmentConfig {
  bool enabled = true;          ///< off: training sees exactly what inference sees
  /// Pad by this many pixels (replicated border), crop back at random; -1 (default): 4, or a
  /// sixteenth of the input side where that is less (2 at 32x32: a photograph that fills its
  /// frame loses its edge to a larger shift).
  int shift_px = -1;
  /// shift_px, with -1 resolved for an input of `input_size` pixels.
  int effective_shift(int input_size) const;
  double rotation_deg = 5.0;    ///< uniform rotation in [-r, r] about the centre
  double brightness = 0.15;     ///< additive, fraction of full scale, uniform in [-b, b]
  double contrast = 0.15;       ///< multiplicative, uniform in [1 - c, 1 + c]
  double saturation = 0.15;     ///< blend with grey, uniform in [1 - s, 1 + s]
  /// Hue rotation, uniform in [-h, h] degrees. 0 (default) keeps the demonstrations' colours;
  /// 180 draws any hue, so the object head must tell classes by shape: for objects whose
  /// colours differ from the demonstrations' (sort3_variant).
  double hue_deg = 0.0;
  /// Probability of a left-right mirror image: for classes that a mirror does not change
  /// (clothes, fruit, tools seen from above), not for text or handed objects.
  double flip_probability = 0.0;
};

enum class Optimizer { kAdam, kSgd };
enum class LrSchedule {
  kConstant,  ///< lr for every epoch
  kCosine,    ///< cosine decay from lr to 1 % of lr over `epochs`
  kStep,      ///< lr times 0.1 every `lr_step_epochs`
};

/// The least optimiser steps of a default-length training (PolicyConfig::epochs 0).
inline constexpr int kMinTrainingSteps = 3000;

struct PolicyConfig {
  // Model.
  Arch arch = Arch::kFast;
  /// Side of the square network input in pixels; 0 = follow the data: still images of one
  /// size (IDX, CIFAR-10, an ImageFolder) their side rounded up to a multiple of 8 (fast) or
  /// 4 (paper), at most the preset's default; video crops the preset's default (fast 96,
  /// paper 480). Must be a multiple of 8 (fast) or 4 (paper).
  int input_size = 0;
  /// Margin added on each side of the object's ROI before cropping, as a fraction of the
  /// ROI's larger side; the crop is square and centred on the ROI.
  double roi_margin = 0.15;

  AugmentConfig augment;

  // Training.
  /// 0 (default): 20, or more for a small training set, so that training takes at least
  /// kMinTrainingSteps optimiser steps (500 photographs make 7 steps an epoch; 20 such epochs
  /// are no training at all).
  int epochs = 0;
  int batch = 64;                 ///< with lr 2e-3: 20 epochs of 60,000 28x28 photographs in 5 min
  Optimizer optimizer = Optimizer::kAdam;
  double lr = 2e-3;               ///< initial learning rate
  double momentum = 0.9;          ///< SGD only
  double weight_decay = 1e-4;     ///< L2 penalty (Adam: coupled, as torch::optim::Adam)
  LrSchedule schedule = LrSchedule::kCosine;
  int lr_step_epochs = 10;        ///< kStep only
  bool balance_classes = true;    ///< loss weights inversely proportional to class frequency
  /// Epochs without validation-loss improvement before stopping; 0 = off; -1 (default): a
  /// quarter of the epochs, at least 5 (5 of 20).
  int early_stop_patience = -1;
  /// Cross-entropy against (1 - e) one-hot + e uniform (fast only; paper keeps its MSE).
  double label_smoothing = 0.0;
  double val_fraction = 0.2;      ///< fraction of episodes (groups) held out for validation
  /// Train on the first this many samples of each object class only (limit_per_class());
  /// 0 = all. For learning curves and small-data experiments such as the paper's ~500 images.
  std::size_t max_per_class = 0;
  /// Episode data sets: the action head learns the phase this many seconds ahead
  /// (anticipate_labels, frames = round(s * fps)); 0 = the phase of the frame itself.
  double action_lookahead_s = 0.0;
  /// fast preset: train on the luminance of colour data (a 1-channel network, model.json
  /// "channels" 1), so the model cannot tell objects by their colour; inference converts
  /// its crops the same way. paper keeps RGB.
  bool grey = false;
  std::uint64_t seed = 1;         ///< drives initialisation, split, shuffling, augmentation
  int threads = 0;                ///< CPU threads for LibTorch and the loader; 0 = all

  /// The effective input size: input_size, or for 0 the size that follows `native_side`
  /// (Dataset::native_side; 0 = video crops: the preset default).
  int effective_input_size(int native_side = 0) const;
  /// epochs, with 0 resolved for `train_samples` training samples at this batch size.
  int effective_epochs(std::size_t train_samples) const;
  /// early_stop_patience, with -1 resolved for a run of `epochs` epochs.
  int effective_patience(int epochs) const;
  /// The effective thread count (resolves 0 to std::thread::hardware_concurrency()).
  int effective_threads() const;

  /// @throws std::invalid_argument "PolicyConfig::batch = 0. Violated constraint: batch >= 1"
  void validate() const;
};

}  // namespace vbc::policy
