#pragma once
/// @file
/// The phase the learned policy's skill pursues, from the CNN's per-frame action probabilities
/// (temporally filtered by policy::PhaseFilter) and the skill's own status.
///
/// The skill works on one phase at a time. It moves on to the next phase when it has reached
/// the goal of the current one (SkillStatus::kPhaseDone, latched) and the CNN has moved past
/// it ("cnn"): the filtered phase is past it, or, once the goal is reached, one classified
/// frame puts more than `frame_share` of its probability on the later phases (the goal gate
/// already rules out a phase entered early, so one confident frame is evidence enough and the
/// filter's lag of half a window no longer loses the race against the patience). Once the object
/// is let go (release, retreat), the next object's approach counts as later. When the
/// CNN has not moved on `patience_s` after the goal was reached, the skill's completion
/// decides ("fallback", counted). A phase is never entered
/// before the skill reached the previous one's goal, so a CNN that runs ahead only makes the
/// transitions immediate. Without ground truth: the gripper's holding sensor tells a drop (in
/// lift or transport: the object is picked again from approach; in place: released), a failed
/// phase is retried from approach (or lift if held), max_attempts per object.

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "vbc/control/phase.hpp"
#include "vbc/control/pick_place_skill.hpp"
#include "vbc/policy/phase_filter.hpp"

namespace vbc::app {

struct PhaseDeciderConfig {
  policy::PhaseFilterConfig filter;  ///< the vote over recent classified frames
  double patience_s = 0.5;  ///< wait for the CNN this long after the skill reached its goal [s]
  /// A frame classified after the goal was reached moves the phase on when its probability of
  /// the later phases is above this, in (0, 1]; > 1 turns single-frame evidence off.
  double frame_share = 0.5;
  /// false: no fallback, only the CNN moves the phase on (`vbc sim --no-fallback`), so a phase
  /// whose goal is reached waits for the CNN however long it takes.
  bool fallback = true;
  int max_attempts = 3;     ///< tries per object; then it is given up

  /// @throws std::invalid_argument "PhaseDeciderConfig::<field> = <v>. Violated constraint: ..."
  void validate() const;
};

/// Why the phase changed on an update.
enum class PhaseChange {
  kNone,
  kCnn,       ///< skill at its goal and the filtered CNN phase past it
  kFallback,  ///< skill at its goal for patience_s, the CNN still in the phase
  kRetry,     ///< the phase failed or the object dropped: again from approach (or lift)
  kRelease,   ///< the object left the gripper during place: release it there
};

/// What an update decided.
struct PhaseDecision {
  control::Phase phase = control::Phase::kApproach;  ///< to pursue now
  PhaseChange change = PhaseChange::kNone;
  bool object_done = false;    ///< retreat finished: the object is handled
  bool object_failed = false;  ///< max_attempts used up: give it up
  bool restart_skill = false;  ///< the skill must forget its phase (a retry)
};

class PhaseDecider {
 public:
  explicit PhaseDecider(PhaseDeciderConfig config = {});

  /// A new object: approach, attempt 1, the filter restarted at approach.
  void start_object();
  /// One classified frame's action probabilities (kPhaseCount values; other sizes are no vote).
  void observe(const std::vector<float>& action_probabilities);
  /// One tick at time t [s]: `last` is the skill's command of the previous tick (nullptr on
  /// the first tick of an object), `holding` the gripper's sensor.
  PhaseDecision update(const control::SkillCommand* last, bool holding, double t);

  control::Phase phase() const { return phase_; }
  /// The filtered CNN phase.
  control::Phase cnn_phase() const;
  /// Transitions so far (all objects): decided with the CNN, by the fallback.
  int cnn_transitions() const { return cnn_; }
  int fallback_transitions() const { return fallback_; }
  /// The same, counted by the phase that was left (retreat: the object's end).
  int cnn_transitions(control::Phase from) const { return cnn_from_[static_cast<std::size_t>(from)]; }
  int fallback_transitions(control::Phase from) const {
    return fallback_from_[static_cast<std::size_t>(from)];
  }

 private:
  PhaseDecision advance(PhaseChange why);
  PhaseDecision retry(bool holding);
  bool cnn_past(control::Phase phase) const;
  double later_share(const std::vector<float>& probabilities) const;

  PhaseDeciderConfig config_;
  policy::PhaseFilter filter_;
  control::Phase phase_ = control::Phase::kApproach;
  bool reached_ = false;
  bool frame_past_ = false;  // a frame since the goal was reached was past the phase
  double reached_at_ = 0;
  int attempts_ = 1;
  int cnn_ = 0, fallback_ = 0;
  std::array<int, control::kPhaseCount> cnn_from_{}, fallback_from_{};
};

}  // namespace vbc::app
