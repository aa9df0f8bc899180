#include "vbc/app/video/held_object_tracker.hpp"

#include <cmath>

#include <opencv2/tracking.hpp>

namespace vbc::app {

HeldObjectTracker::HeldObjectTracker() = default;
HeldObjectTracker::~HeldObjectTracker() = default;
HeldObjectTracker::HeldObjectTracker(HeldObjectTracker&&) noexcept = default;
HeldObjectTracker& HeldObjectTracker::operator=(HeldObjectTracker&&) noexcept = default;

namespace {
cv::Point2d centre(const cv::Rect& r) { return {r.x + 0.5 * r.width, r.y + 0.5 * r.height}; }
}  // namespace

void HeldObjectTracker::start(const cv::Mat& frame, const cv::Rect& object_box, const cv::Rect& window,
                              bool follow_rows) {
  stop();
  const cv::Rect inside = object_box & cv::Rect(0, 0, frame.cols, frame.rows);
  if (inside.area() <= 0) return;
  cv::TrackerCSRT::Params params;
  tracker_ = cv::TrackerCSRT::create(params);
  tracker_->init(frame, inside);
  window_ = window;
  start_ = centre(inside);
  follow_rows_ = follow_rows;
}

std::optional<cv::Rect> HeldObjectTracker::update(const cv::Mat& frame) {
  if (!tracker_) return std::nullopt;
  cv::Rect found;
  if (!tracker_->update(frame, found) || found.area() <= 0) {
    stop();
    return std::nullopt;
  }
  const cv::Point2d moved = centre(found) - start_;
  return cv::Rect(window_.x + static_cast<int>(std::lround(moved.x)), window_.y + (follow_rows_ ? static_cast<int>(std::lround(moved.y)) : 0),
                  window_.width, window_.height);
}

void HeldObjectTracker::stop() { tracker_.reset(); }

}  // namespace vbc::app
