#include "vbc/policy/phase_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vbc::policy {

void PhaseFilterConfig::validate() const {
  auto fail = [](const char* field, double value, const char* rule) {
    std::ostringstream msg;
    msg << "PhaseFilterConfig::" << field << " = " << value << ". Violated constraint: " << rule;
    throw std::invalid_argument(msg.str());
  };
  if (window < 1) fail("window", window, "window >= 1");
  if (!(switch_share > 0 && switch_share <= 1)) fail("switch_share", switch_share, "0 < switch_share <= 1");
  if (max_skip < 0) fail("max_skip", max_skip, "max_skip >= 0");
}

PhaseFilter::PhaseFilter(std::size_t phase_count, PhaseFilterConfig config)
    : phase_count_(phase_count), config_(config) {
  config_.validate();
  if (phase_count_ == 0) throw std::invalid_argument("PhaseFilter: phase_count must be >= 1");
}

void PhaseFilter::reset() { reset(0); }

void PhaseFilter::reset(std::size_t phase) {
  if (phase >= phase_count_) {
    throw std::out_of_range("PhaseFilter::reset: phase " + std::to_string(phase) + " >= phase_count " +
                            std::to_string(phase_count_));
  }
  window_.clear();
  phase_ = phase;
  frames_in_phase_ = 0;
}

std::size_t PhaseFilter::update(const std::vector<float>& probabilities) {
  ++frames_in_phase_;
  const bool valid = probabilities.size() == phase_count_ &&
                     std::all_of(probabilities.begin(), probabilities.end(),
                                 [](float p) { return std::isfinite(p) && p >= 0; });
  if (valid) {
    // Normalise so each frame casts one vote, however its scores are scaled.
    const float sum = std::accumulate(probabilities.begin(), probabilities.end(), 0.0f);
    std::vector<float> vote(phase_count_, 0.0f);
    if (sum > 0) {
      for (std::size_t i = 0; i < phase_count_; ++i) vote[i] = probabilities[i] / sum;
    }
    window_.push_back(std::move(vote));
    if (window_.size() > static_cast<std::size_t>(config_.window)) window_.pop_front();
  }
  if (window_.empty()) return phase_;

  std::vector<double> share(phase_count_, 0.0);
  for (const auto& v : window_) {
    for (std::size_t i = 0; i < phase_count_; ++i) share[i] += v[i];
  }
  for (auto& s : share) s /= static_cast<double>(config_.window);  // an unfilled window votes less

  std::size_t next = phase_;
  if (!config_.ordered) {
    next = static_cast<std::size_t>(std::max_element(share.begin(), share.end()) - share.begin());
  } else {
    // The next phase, else (max_skip) the nearest later one, with a majority over this one.
    for (std::size_t step = 1; step <= static_cast<std::size_t>(config_.max_skip) + 1 && step < phase_count_; ++step) {
      const std::size_t later = (phase_ + step) % phase_count_;
      if (share[later] >= config_.switch_share && share[later] > share[phase_]) {
        next = later;
        break;
      }
    }
  }
  if (next != phase_) {
    phase_ = next;
    frames_in_phase_ = 0;
    // The votes that moved us on are spent: the new phase starts from a clean window, so
    // the one after it needs its own majority.
    window_.clear();
  }
  return phase_;
}

}  // namespace vbc::policy
