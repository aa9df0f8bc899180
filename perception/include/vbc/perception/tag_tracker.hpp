#pragma once
/// @file
/// Keeps tags through frames where detection fails (blur, partial occlusion): ViSP's KLT
/// tracker follows features inside each tag (its outer and bit corners) from the previous
/// frame, a RANSAC fit of their rigid image motion (rotation and translation: the scale is
/// kept, as blur biases it) carries the tag's corners over, the pose is re-estimated from
/// them with the previous pose as tie-break, and a tag undetected for too long is reported
/// lost. Tracking is meant for short gaps: motion in depth while tracked is not followed.

#include <array>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>

#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_pose.hpp"

namespace vbc::perception {

/// Settings of TagTracker.
struct TagTrackerConfig {
  /// A tag not detected for more than this many consecutive frames is reported lost, even if
  /// KLT still follows it (its drift is unbounded) (>= 0; 0 disables tracking).
  int max_lost_frames = 10;
  /// KLT window edge, px (odd, >= 5).
  int klt_window_px = 15;
  /// KLT pyramid levels above the image (0 to 6).
  int klt_pyramid_levels = 3;
  /// A tracked tag whose corners fit its pose worse than this is lost, px (> 0).
  double max_tracked_reprojection_px = 1.5;

  /// @throws std::invalid_argument "TagTrackerConfig::<field> = <value>. Violated constraint: ..."
  void validate() const;
};

/// A tag in the current frame.
struct TrackedTag {
  TagFamily family = TagFamily::k36h11;
  int id = 0;
  std::array<vpImagePoint, 4> corners;
  vpImagePoint center;
  /// False when detected in this frame, true when followed by KLT.
  bool tracked = false;
  /// Frames since the last detection (0 when detected now).
  int frames_since_detection = 0;
  /// The pose, when intrinsics and the tag's size are known; estimated with the previous
  /// frame's pose as the tie-break of the planar ambiguity.
  std::optional<TagPose> pose;
};

/// What one frame did to the tracks.
struct TrackerFrame {
  std::vector<TrackedTag> tags;
  /// Tags tracked until the previous frame and lost in this one (family, id).
  std::vector<std::pair<TagFamily, int>> lost;
};

/// Tracks detected tags between frames. Not thread-safe; one instance per video stream.
class TagTracker {
 public:
  /// Size (black-square edge, m) of a tag, or nullopt when unknown (then no pose).
  using TagSizeFn = std::function<std::optional<double>(TagFamily, int)>;

  /// @param[in] config    validated here
  /// @param[in] cam       intrinsics for poses; nullopt: corners only
  /// @param[in] tag_size  size of each tag; may be empty when `cam` is nullopt
  /// @throws std::invalid_argument for an invalid config or camera.
  TagTracker(TagTrackerConfig config, std::optional<vpCameraParameters> cam, TagSizeFn tag_size);

  /// Merges this frame's detections with the tracks of the previous frame. `image` must be
  /// the frame the detections come from, of the same size for the whole stream.
  /// @throws std::invalid_argument if the image is empty or its size changed.
  TrackerFrame update(const vpImage<unsigned char>& image,
                      const std::vector<TagDetection>& detections);

  /// Forgets every track (e.g. on a cut in the video).
  void reset();

 private:
  std::optional<TagPose> pose_of(const TrackedTag& tag, const vpHomogeneousMatrix* previous) const;
  // The corners of tracks_[pending[n]] moved from `previous` into `current`, or nullopt.
  std::vector<std::optional<std::array<vpImagePoint, 4>>> follow(
      const cv::Mat& previous, const cv::Mat& current,
      const std::vector<std::size_t>& pending) const;

  TagTrackerConfig config_;
  std::optional<vpCameraParameters> cam_;
  TagSizeFn tag_size_;
  std::vector<TrackedTag> tracks_;
  cv::Mat previous_image_;
};

}  // namespace vbc::perception
