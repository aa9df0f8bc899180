#pragma once
/// @file
/// Temporal filter of the action phase predicted frame by frame: a soft vote over a window of
/// recent frames, under the phase order (a phase may only hold or move to the next one, and
/// after the last comes the first again, for the next object). Flicker of the classifier never
/// reaches the controller, and a phase is never skipped unless `max_skip` allows it.

#include <cstddef>
#include <deque>
#include <vector>

namespace vbc::policy {

struct PhaseFilterConfig {
  /// Frames voted over (>= 1). Larger is steadier and later by about window / 2 frames.
  int window = 7;
  /// The vote share the next phase needs to take over (0.5 = a majority), in (0, 1].
  double switch_share = 0.5;
  /// Enforce the phase order (otherwise the plain windowed vote is returned).
  bool ordered = true;
  /// Phases the order may skip (>= 0): a later phase up to this many beyond the next one takes
  /// over on the same majority when the next one has none. For recorded video, where a short
  /// phase (the 0.4 s grasp) may never win a window; the controller keeps 0.
  int max_skip = 0;

  /// @throws std::invalid_argument "PhaseFilterConfig::<field> = <v>. Violated constraint: ..."
  void validate() const;
};

class PhaseFilter {
 public:
  /// @param[in] phase_count  number of phases (classes of the action head), >= 1
  PhaseFilter(std::size_t phase_count, PhaseFilterConfig config = {});

  /// Feeds one frame's phase probabilities (size phase_count, any non-negative weights) and
  /// returns the filtered phase index. Before any frame the phase is the first one (0).
  /// Non-finite or wrongly sized input counts as no vote.
  std::size_t update(const std::vector<float>& probabilities);

  /// The filtered phase after the last update.
  std::size_t phase() const { return phase_; }
  /// Frames since the filtered phase last changed.
  std::size_t frames_in_phase() const { return frames_in_phase_; }
  /// Back to the first phase with an empty window (a new episode).
  void reset();
  /// To phase `phase` with an empty window: when the caller moved on without the filter (a
  /// retry, or the controller's own completion), the vote restarts from where it stands.
  /// @throws std::out_of_range when phase >= phase_count.
  void reset(std::size_t phase);

 private:
  std::size_t phase_count_;
  PhaseFilterConfig config_;
  std::deque<std::vector<float>> window_;
  std::size_t phase_ = 0;
  std::size_t frames_in_phase_ = 0;
};

}  // namespace vbc::policy
