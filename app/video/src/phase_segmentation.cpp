#include "vbc/app/video/phase_segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vbc::app {

void PhaseSegmentationConfig::validate() const {
  const auto fail = [](const std::string& field, double v, const std::string& rule) {
    throw std::invalid_argument("PhaseSegmentationConfig::" + field + " = " + std::to_string(v) +
                                ". Violated constraint: " + rule);
  };
  if (!(skip_cost <= 0)) fail("skip_cost", skip_cost, "skip_cost <= 0");
  if (max_skip < 0) fail("max_skip", max_skip, "max_skip >= 0");
  if (!(floor > 0 && floor < 1)) fail("floor", floor, "0 < floor < 1");
  if (reference_phase < 0) fail("reference_phase", reference_phase, "reference_phase >= 0");
}

std::vector<SegmentedFrame> segment_phases(
    const std::vector<std::vector<std::optional<std::vector<float>>>>& probabilities,
    const std::vector<std::size_t>& order, std::size_t phase_count, const PhaseSegmentationConfig& config) {
  config.validate();
  if (phase_count == 0) throw std::invalid_argument("segment_phases: phase_count must be >= 1");
  std::size_t frames = 0;
  for (const auto& object : probabilities) frames = std::max(frames, object.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (order[i] >= probabilities.size()) {
      throw std::invalid_argument("segment_phases: order[" + std::to_string(i) + "] = " + std::to_string(order[i]) +
                                  ". Violated constraint: < " + std::to_string(probabilities.size()) + " objects");
    }
    if (std::count(order.begin(), order.end(), order[i]) > 1) {
      throw std::invalid_argument("segment_phases: object " + std::to_string(order[i]) + " appears twice in order");
    }
  }
  std::vector<SegmentedFrame> out(frames);
  if (order.empty() || frames == 0) return out;

  // The chain: state c is phase c % P of the object order[c / P].
  const std::size_t P = phase_count, S = order.size() * P;
  // Scores are log-likelihood ratios against the reference phase (the approach, whose window
  // shows an idle object): a later phase scores where the window shows it more than an idle
  // object, the reference phase and frames without a window of the active object score 0.
  const std::size_t reference = static_cast<std::size_t>(config.reference_phase);
  if (reference >= P) {
    throw std::invalid_argument("PhaseSegmentationConfig::reference_phase = " + std::to_string(reference) +
                                ". Violated constraint: < phase_count " + std::to_string(P));
  }
  const auto emission = [&](std::size_t t, std::size_t c) {
    const std::size_t p = c % P;
    const auto& seq = probabilities[order[c / P]];
    if (p == reference || t >= seq.size() || !seq[t]) return 0.0;
    const std::vector<float>& v = *seq[t];
    if (v.size() != P) {
      throw std::invalid_argument("segment_phases: frame " + std::to_string(t) + " has " + std::to_string(v.size()) +
                                  " probabilities. Violated constraint: phase_count = " + std::to_string(P));
    }
    const auto clean = [&](float x) { return std::isfinite(x) && x > 0 ? double(x) : 0.0; };
    double sum = 0;
    for (float x : v) sum += clean(x);
    if (!(sum > 0)) return 0.0;
    return std::log(std::max(clean(v[p]) / sum, config.floor)) - std::log(std::max(clean(v[reference]) / sum, config.floor));
  };

  const double none = -std::numeric_limits<double>::infinity();
  const auto jumps = static_cast<std::size_t>(config.max_skip) + 1;
  std::vector<double> score(S, none), next(S);
  std::vector<std::vector<std::size_t>> from(frames, std::vector<std::size_t>(S, 0));
  for (std::size_t c = 0; c < std::min(S, jumps); ++c) score[c] = config.skip_cost * double(c) + emission(0, c);
  for (std::size_t t = 1; t < frames; ++t) {
    for (std::size_t c = 0; c < S; ++c) {
      double best = none;
      std::size_t arg = c;
      for (std::size_t back = 0; back <= jumps && back <= c; ++back) {  // stay, step, or skip
        const std::size_t b = c - back;
        const double s = score[b] + (back > 1 ? config.skip_cost * double(back - 1) : 0.0);
        if (s > best) {
          best = s;
          arg = b;
        }
      }
      next[c] = best == none ? none : best + emission(t, c);
      from[t][c] = arg;
    }
    score.swap(next);
  }
  std::size_t c = static_cast<std::size_t>(std::max_element(score.begin(), score.end()) - score.begin());
  for (std::size_t t = frames; t-- > 0;) {
    out[t] = {static_cast<int>(order[c / P]), static_cast<int>(c % P)};
    if (t > 0) c = from[t][c];
  }
  return out;
}

std::vector<std::vector<int>> first_frames(const std::vector<SegmentedFrame>& frames, std::size_t objects,
                                           std::size_t phase_count) {
  std::vector<std::vector<int>> first(objects, std::vector<int>(phase_count, -1));
  for (std::size_t t = 0; t < frames.size(); ++t) {
    const SegmentedFrame& f = frames[t];
    if (f.object < 0 || f.phase < 0 || std::size_t(f.object) >= objects || std::size_t(f.phase) >= phase_count) continue;
    int& slot = first[std::size_t(f.object)][std::size_t(f.phase)];
    if (slot < 0) slot = static_cast<int>(t);
  }
  return first;
}

}  // namespace vbc::app
