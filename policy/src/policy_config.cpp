#include "vbc/policy/policy_config.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace vbc::policy {

std::string arch_name(Arch arch) { return arch == Arch::kPaper ? "paper" : "fast"; }

Arch parse_arch(const std::string& name) {
  if (name == "fast") return Arch::kFast;
  if (name == "paper") return Arch::kPaper;
  throw std::invalid_argument("unknown architecture '" + name + "' (expected fast or paper)");
}

int PolicyConfig::effective_input_size(int native_side) const {
  if (input_size != 0) return input_size;
  const int preset = arch == Arch::kPaper ? 480 : 96;
  if (native_side <= 0) return preset;
  // Upsampling a 28x28 photograph to 96x96 adds no information, only cost.
  const int multiple = arch == Arch::kPaper ? 4 : 8;
  const int rounded = (native_side + multiple - 1) / multiple * multiple;
  return std::clamp(rounded, 2 * multiple, preset);
}

int PolicyConfig::effective_threads() const {
  if (threads > 0) return threads;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

int PolicyConfig::effective_epochs(std::size_t train_samples) const {
  if (epochs > 0) return epochs;
  const std::size_t per_epoch = std::max<std::size_t>(1, (train_samples + batch - 1) / static_cast<std::size_t>(batch));
  const auto needed = static_cast<int>((kMinTrainingSteps + per_epoch - 1) / per_epoch);
  return std::max(20, needed);
}

int PolicyConfig::effective_patience(int run_epochs) const {
  return early_stop_patience >= 0 ? early_stop_patience : std::max(5, run_epochs / 4);
}

int AugmentConfig::effective_shift(int input_size) const {
  return shift_px >= 0 ? shift_px : std::min(4, std::max(1, input_size / 16));
}

namespace {

template <typename T>
void require(bool ok, const char* field, T value, const char* constraint) {
  if (ok) return;
  std::ostringstream msg;
  msg << "PolicyConfig::" << field << " = " << value << ". Violated constraint: " << constraint;
  throw std::invalid_argument(msg.str());
}

}  // namespace

void PolicyConfig::validate() const {
  const int size = effective_input_size();
  require(input_size >= 0, "input_size", input_size, "input_size >= 0");
  if (arch == Arch::kFast) {
    require(size >= 16 && size % 8 == 0, "input_size", size,
            "input_size >= 16 and a multiple of 8 for arch fast");
  } else {
    require(size >= 8 && size % 4 == 0, "input_size", size,
            "input_size >= 8 and a multiple of 4 for arch paper");
  }
  require(roi_margin >= 0.0 && roi_margin <= 2.0, "roi_margin", roi_margin,
          "0 <= roi_margin <= 2");
  require(augment.shift_px >= -1 && augment.shift_px <= size / 4, "augment.shift_px",
          augment.shift_px, "-1 <= augment.shift_px <= input_size / 4");
  require(augment.rotation_deg >= 0.0 && augment.rotation_deg <= 45.0, "augment.rotation_deg",
          augment.rotation_deg, "0 <= augment.rotation_deg <= 45");
  require(augment.brightness >= 0.0 && augment.brightness < 1.0, "augment.brightness",
          augment.brightness, "0 <= augment.brightness < 1");
  require(augment.contrast >= 0.0 && augment.contrast < 1.0, "augment.contrast",
          augment.contrast, "0 <= augment.contrast < 1");
  require(augment.saturation >= 0.0 && augment.saturation < 1.0, "augment.saturation",
          augment.saturation, "0 <= augment.saturation < 1");
  require(augment.hue_deg >= 0.0 && augment.hue_deg <= 180.0, "augment.hue_deg", augment.hue_deg,
          "0 <= augment.hue_deg <= 180");
  require(augment.flip_probability >= 0.0 && augment.flip_probability <= 1.0,
          "augment.flip_probability", augment.flip_probability, "0 <= augment.flip_probability <= 1");
  require(label_smoothing >= 0.0 && label_smoothing < 1.0, "label_smoothing", label_smoothing,
          "0 <= label_smoothing < 1");
  require(action_lookahead_s >= 0.0 && action_lookahead_s <= 10.0, "action_lookahead_s", action_lookahead_s,
          "0 <= action_lookahead_s <= 10");
  require(!(grey && arch == Arch::kPaper), "grey", grey ? 1 : 0,
          "grey only with the fast preset (paper, the reference design, takes RGB)");
  require(epochs >= 0, "epochs", epochs, "epochs >= 0 (0: by the training set's size)");
  require(batch >= 1, "batch", batch, "batch >= 1");
  require(lr > 0.0 && lr < 10.0, "lr", lr, "0 < lr < 10");
  require(momentum >= 0.0 && momentum < 1.0, "momentum", momentum, "0 <= momentum < 1");
  require(weight_decay >= 0.0, "weight_decay", weight_decay, "weight_decay >= 0");
  require(lr_step_epochs >= 1, "lr_step_epochs", lr_step_epochs, "lr_step_epochs >= 1");
  require(early_stop_patience >= -1, "early_stop_patience", early_stop_patience,
          "early_stop_patience >= -1 (-1: a quarter of the epochs)");
  require(val_fraction >= 0.0 && val_fraction < 1.0, "val_fraction", val_fraction,
          "0 <= val_fraction < 1");
  require(threads >= 0, "threads", threads, "threads >= 0");
}

}  // namespace vbc::policy
