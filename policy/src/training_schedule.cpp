// The learning-rate schedule and class-balancing weights of trainer.hpp: plain arithmetic,
// outside the LibTorch module so that the rest of vbc can use them without loading it.
#include <cmath>

#include "vbc/policy/trainer.hpp"

namespace vbc::policy {

std::vector<float> balanced_class_weights(const std::vector<std::size_t>& counts) {
  std::size_t n = 0;
  for (auto c : counts) n += c;
  std::vector<float> w(counts.size(), 0.0F);
  for (std::size_t c = 0; c < counts.size(); ++c) {
    if (counts[c]) w[c] = static_cast<float>(n) / static_cast<float>(counts.size() * counts[c]);
  }
  return w;
}

double learning_rate(const PolicyConfig& c, int epoch0) {
  switch (c.schedule) {
    case LrSchedule::kConstant: return c.lr;
    case LrSchedule::kStep: return c.lr * std::pow(0.1, epoch0 / c.lr_step_epochs);
    case LrSchedule::kCosine: {
      const double lo = 0.01 * c.lr;
      return lo + (c.lr - lo) * 0.5 * (1.0 + std::cos(M_PI * epoch0 / c.epochs));
    }
  }
  return c.lr;
}

}  // namespace vbc::policy
