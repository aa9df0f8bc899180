#pragma once
/// @file
/// The image window of an object while the gripper hides its tag (`vbc run`). A recorded
/// demonstration gives no kinematics, so the window the action head reads follows the object by
/// appearance: OpenCV's CSRT tracker, started on the object's projected box at its last tag
/// sighting, follows the object (and the gripper closing on it) until the tag is seen again or
/// the tracker loses it; the window keeps its size and its offset from the object (a window
/// standing on the table, ROI kind table_window, only its columns: a lift raises the object in
/// it, as the training frames show; a move across the table is mostly sideways in the image). Only the
/// object being handled is followed (the caller decides): an idle object that the arm merely
/// passes in front of would drag its window along with the arm.

#include <memory>
#include <optional>

#include <opencv2/core.hpp>

namespace cv {
class Tracker;
}

namespace vbc::app {

class HeldObjectTracker {
 public:
  HeldObjectTracker();
  ~HeldObjectTracker();
  HeldObjectTracker(HeldObjectTracker&&) noexcept;
  HeldObjectTracker& operator=(HeldObjectTracker&&) noexcept;

  /// Starts following the object inside `object_box` as `frame` (BGR) shows it, `window`
  /// being the action head's window then; a box of no area inside the frame starts nothing.
  /// `follow_rows` false: the window moves with the object's columns alone.
  void start(const cv::Mat& frame, const cv::Rect& object_box, const cv::Rect& window, bool follow_rows = true);
  /// The window in the next frame, or nullopt when not started or lost (then stopped).
  std::optional<cv::Rect> update(const cv::Mat& frame);
  void stop();
  bool active() const { return static_cast<bool>(tracker_); }

 private:
  cv::Ptr<cv::Tracker> tracker_;
  cv::Rect window_;     // at the start
  cv::Point2d start_;   // the object box's centre at the start
  bool follow_rows_ = true;
};

}  // namespace vbc::app
