#pragma once
/// @file
/// Tag detection that searches where tags were last seen: between periodic full-frame
/// searches, libapriltag runs only on grid-aligned windows around the previous detections.
/// libapriltag's thresholding, segmentation and decoding are local (4 px tiles, 3x3 tile
/// neighbourhoods), so a tag well inside its window gives the same corners as in the full
/// frame, at the cost of the window's area instead of the image's.

#include <cstddef>
#include <optional>
#include <vector>

#include <visp3/core/vpImage.h>
#include <visp3/core/vpRect.h>

#include "vbc/perception/tag_detector.hpp"

namespace vbc::perception {

/// When to search the whole frame, and how much context each window keeps.
struct RegionSearchConfig {
  /// Every this many calls the whole frame is searched, finding tags that came into view
  /// (>= 1; 1 = always the full frame, exactly TagDetector).
  int full_search_every = 10;
  /// Each window extends a tag's bounding box by this fraction of its larger side, on every
  /// side, for the motion between calls (>= 0).
  double margin_fraction = 0.5;
  /// ... and by at least this many pixels: libapriltag's thresholds need four 4 px tiles of
  /// context to come out as in the full frame (>= 16).
  int margin_px = 24;
  /// A tag missing from its window is searched there for this many more calls, then
  /// forgotten until a full search finds it again (>= 0).
  int keep_lost_calls = 3;
  /// When the windows cover more than this fraction of the frame, the full frame is searched
  /// instead (0 < f <= 1).
  double max_window_fraction = 0.6;
  /// A tag missing from its window makes the next call a full search: a tag that moved
  /// farther than its margin between two frames (a fast servo) is found again one frame
  /// later instead of at the next periodic full search, up to full_search_every frames later.
  bool full_search_after_miss = false;

  /// @throws std::invalid_argument "RegionSearchConfig::<field> = <value>. Violated constraint: ..."
  void validate() const;
};

/// A TagDetector that searches windows around the previous detections between full searches.
/// One per camera stream: it keeps the stream's last detections. Not thread-safe.
class RegionTagDetector {
 public:
  /// @throws std::invalid_argument if either config is invalid.
  explicit RegionTagDetector(TagDetectorConfig detector = {}, RegionSearchConfig search = {});

  /// The tags of the configured families in `image`, sorted as TagDetector sorts them.
  /// @throws std::invalid_argument if the image is empty.
  std::vector<TagDetection> detect(const vpImage<unsigned char>& image);

  /// The windows the next detect() of a `width` x `height` image will search; nullopt when it
  /// will search the whole frame. A reader that renders or fetches only what is searched
  /// asks here first.
  std::optional<std::vector<vpRect>> next_windows(unsigned width, unsigned height) const;

  /// Forgets every tag: the next call searches the full frame.
  void reset();

  /// Whether the last call searched the whole frame.
  bool last_search_was_full() const { return last_full_; }
  /// The windows the last call searched (empty after a full search), in pixels.
  const std::vector<vpRect>& last_windows() const { return windows_; }
  const TagDetectorConfig& config() const { return detector_.config(); }

 private:
  struct Known {
    TagDetection last;
    int missed = 0;  ///< calls since it was last found
  };

  std::vector<vpRect> windows_for(unsigned width, unsigned height) const;

  TagDetector detector_;
  RegionSearchConfig search_;
  std::vector<Known> known_;
  std::vector<vpRect> windows_;
  long calls_ = 0;
  bool last_full_ = false;
  bool full_next_ = false;  // a window missed its tag (full_search_after_miss)
  unsigned width_ = 0, height_ = 0;
};

}  // namespace vbc::perception
