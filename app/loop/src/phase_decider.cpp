#include "vbc/app/loop/phase_decider.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vbc::app {

using control::Phase;
using control::SkillStatus;

namespace {

std::size_t index(Phase p) { return static_cast<std::size_t>(p); }

// Whether phase `j` comes after phase `i` in the cycle of one object. Once the object is let
// go (release, retreat), the next object's approach is later too: the CNN, which sees the
// empty gripper leave the bin, calls those frames approach more readily than release or retreat.
bool later_phase(std::size_t i, std::size_t j) {
  return j > i || (i >= index(Phase::kRelease) && j == index(Phase::kApproach));
}

}  // namespace

void PhaseDeciderConfig::validate() const {
  filter.validate();
  auto fail = [](const char* field, double value, const char* rule) {
    std::ostringstream msg;
    msg << "PhaseDeciderConfig::" << field << " = " << value << ". Violated constraint: " << rule;
    throw std::invalid_argument(msg.str());
  };
  if (!(patience_s >= 0 && std::isfinite(patience_s))) fail("patience_s", patience_s, "patience_s >= 0");
  if (max_attempts < 1) fail("max_attempts", max_attempts, "max_attempts >= 1");
  if (!(frame_share > 0)) fail("frame_share", frame_share, "frame_share > 0");
}

PhaseDecider::PhaseDecider(PhaseDeciderConfig config)
    : config_((config.validate(), config)), filter_(control::kPhaseCount, config_.filter) {}

void PhaseDecider::start_object() {
  phase_ = Phase::kApproach;
  reached_ = false;
  frame_past_ = false;
  attempts_ = 1;
  filter_.reset(index(Phase::kApproach));
}

void PhaseDecider::observe(const std::vector<float>& action_probabilities) {
  filter_.update(action_probabilities);
  if (reached_ && later_share(action_probabilities) > config_.frame_share) frame_past_ = true;
}

// The share of a frame's probability on the phases after the current one (later_phase). 0 for
// a malformed frame.
double PhaseDecider::later_share(const std::vector<float>& p) const {
  if (p.size() != control::kPhaseCount) return 0;
  double total = 0, later = 0;
  const std::size_t i = index(phase_);
  for (std::size_t j = 0; j < p.size(); ++j) {
    if (!std::isfinite(p[j]) || p[j] < 0) return 0;
    total += p[j];
    if (later_phase(i, j)) later += p[j];
  }
  return total > 0 ? later / total : 0;
}

Phase PhaseDecider::cnn_phase() const { return static_cast<Phase>(filter_.phase()); }

bool PhaseDecider::cnn_past(Phase phase) const {
  return later_phase(index(phase), filter_.phase());
}

PhaseDecision PhaseDecider::update(const control::SkillCommand* last, bool holding, double t) {
  PhaseDecision d;
  d.phase = phase_;
  if (last == nullptr || last->phase != phase_) return d;  // the skill has not run this phase yet
  if (!holding && (phase_ == Phase::kLift || phase_ == Phase::kTransport)) return retry(false);
  if (!holding && phase_ == Phase::kPlace) {
    phase_ = Phase::kRelease;  // slipped out over the bin: open, then retreat
    reached_ = false;
    frame_past_ = false;
    filter_.reset(index(phase_));
    d.phase = phase_;
    d.change = PhaseChange::kRelease;
    return d;
  }
  if (last->status == SkillStatus::kPhaseDone && !reached_) {
    reached_ = true;
    reached_at_ = t;
  }
  if (last->status == SkillStatus::kFailed && !reached_) return retry(holding);
  if (reached_) {
    if (cnn_past(phase_) || frame_past_) return advance(PhaseChange::kCnn);
    if (config_.fallback && t - reached_at_ >= config_.patience_s - 1e-9) {
      return advance(PhaseChange::kFallback);
    }
  }
  return d;
}

PhaseDecision PhaseDecider::advance(PhaseChange why) {
  (why == PhaseChange::kCnn ? cnn_ : fallback_) += 1;
  (why == PhaseChange::kCnn ? cnn_from_ : fallback_from_)[index(phase_)] += 1;
  PhaseDecision d;
  d.change = why;
  if (phase_ == Phase::kRetreat) {
    d.phase = phase_;
    d.object_done = true;
    return d;
  }
  phase_ = *control::next_phase(phase_);
  reached_ = false;
  frame_past_ = false;
  // A filter left behind (the fallback moved on without it) restarts where the skill is.
  if (!cnn_past(phase_) && filter_.phase() != index(phase_)) filter_.reset(index(phase_));
  d.phase = phase_;
  return d;
}

PhaseDecision PhaseDecider::retry(bool holding) {
  PhaseDecision d;
  d.change = PhaseChange::kRetry;
  if (++attempts_ > config_.max_attempts) {
    d.phase = phase_;
    d.object_failed = true;
    return d;
  }
  phase_ = holding ? Phase::kLift : Phase::kApproach;
  reached_ = false;
  frame_past_ = false;
  filter_.reset(index(phase_));
  d.phase = phase_;
  d.restart_skill = true;
  return d;
}

}  // namespace vbc::app
