#pragma once
/// @file
/// The phases of a whole recorded demonstration, decoded after the video has been read (`vbc
/// run`): one arm handles the objects one at a time, each through every phase in order
/// (approach ... retreat), the next object's approach following the last one's retreat. Given
/// the action head's probabilities for each object's window in each frame and the order in
/// which the objects were handled, the Viterbi path through that chain of phases is the
/// labelling most likely under the model's own probabilities; an object outside its stretch of
/// the chain is in no phase ("none"), whatever the action head says of its window then. An
/// idle object's window looks like an approach (the arm is still away from it), so each frame
/// scores a phase by how much more the window shows it than an approach (log-likelihood ratio;
/// the approach itself and frames with no window of the active object score 0): the previous
/// object's retreat ends where its own window stops showing a retreat, and the approach lasts
/// until the object's window shows the next phase. A phase may be skipped at a cost (a 0.4 s
/// grasp the head never names).

#include <cstddef>
#include <optional>
#include <vector>

namespace vbc::app {

struct PhaseSegmentationConfig {
  /// Log-probability charged per skipped phase (<= 0): a skip must be bought by frames that fit
  /// the later phase better by this much in all.
  double skip_cost = -8.0;
  int max_skip = 2;         ///< phases of the chain a step may skip, an object's end included (>= 0)
  double floor = 1e-4;      ///< probabilities below this count as this (> 0)
  /// The phase whose window cannot tell it from no phase at all, against which every frame's
  /// phases are scored: the approach (0).
  int reference_phase = 0;
  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

/// One frame of the decoded demonstration.
struct SegmentedFrame {
  int object = -1;  ///< index into the caller's objects; -1 only when no object was handled
  int phase = -1;   ///< 0 .. phase_count - 1
};

/// @param[in] probabilities  [object][frame]: the action head's probabilities for that object's
///   window in that frame (phase_count values), or nullopt where it had no window
/// @param[in] order  the objects in the order they were handled (indices into probabilities);
///   the others stay in no phase throughout
/// @param[in] phase_count  phases per object (>= 1)
/// @return one SegmentedFrame per frame (the longest of the objects' sequences)
/// @throws std::invalid_argument for an order index out of range, a repeated one, or a
///   probability vector of another size than phase_count.
std::vector<SegmentedFrame> segment_phases(
    const std::vector<std::vector<std::optional<std::vector<float>>>>& probabilities,
    const std::vector<std::size_t>& order, std::size_t phase_count,
    const PhaseSegmentationConfig& config = {});

/// First frame of each (object, phase) in a segmentation: [object][phase], -1 where never.
std::vector<std::vector<int>> first_frames(const std::vector<SegmentedFrame>& frames,
                                           std::size_t objects, std::size_t phase_count);

}  // namespace vbc::app
