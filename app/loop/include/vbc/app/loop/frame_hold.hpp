#pragma once
// A zero-order hold for a camera's detections: when a frame is lost (not delivered at all,
// as opposed to delivered without the tag), the last frame's detections stand in for up to
// `max_ticks` ticks, as a real controller holds its last measurement. Without it a servo
// treats each dropped frame as lost features and brakes.

#include <vector>

#include "vbc/perception/tag_detector.hpp"

namespace vbc::app {

class FrameHold {
 public:
  explicit FrameHold(int max_ticks = 3) : max_ticks_(max_ticks) {}

  /// `delivered`: whether this tick's frame arrived; `tags`: its detections, replaced by the
  /// held ones when it did not. @returns whether `tags` now holds a frame's detections.
  bool update(bool delivered, std::vector<perception::TagDetection>& tags) {
    if (delivered) {
      last_ = tags;
      held_ = 0;
      has_ = true;
      return true;
    }
    if (!has_ || held_ >= max_ticks_) return false;
    ++held_;
    tags = last_;
    return true;
  }

 private:
  int max_ticks_;
  int held_ = 0;
  bool has_ = false;
  std::vector<perception::TagDetection> last_;
};

}  // namespace vbc::app
