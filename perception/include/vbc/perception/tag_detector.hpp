#pragma once
/// @file
/// AprilTag detection over the system libapriltag 3.3 (every family, unlike ViSP's bundled
/// copy), with corners reported in ViSP's pixel convention.

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpRect.h>

#include "vbc/perception/tag_family.hpp"

// libapriltag's C types, kept out of this header (the library is a private dependency).
struct apriltag_detector;
struct apriltag_family;

namespace vbc::perception {

/// Settings of the libapriltag detector. Defaults are libapriltag's own, except one thread.
struct TagDetectorConfig {
  /// Families searched in every image (at least one, no duplicates).
  std::vector<TagFamily> families{TagFamily::k36h11};
  /// Quad detection runs on an image decimated by this factor (>= 1); decoding and edge
  /// refinement still use the full image. 2 is about 3x faster at 640x480.
  double quad_decimate = 1.0;
  /// Worker threads of libapriltag (>= 1).
  int threads = 1;
  /// Gaussian blur (sigma, px) before quad detection; 0 = none, negative sharpens (> -10).
  double quad_sigma = 0.0;
  /// Snap quad edges to strong gradients of the full image (improves corners when decimating).
  bool refine_edges = true;
  /// vbc's sub-pixel corner refinement after libapriltag's: each outer edge is relocated from
  /// bilinear intensity profiles and the fitted lines are intersected. On sharp renders it cuts
  /// the worst corner error from 0.26 to 0.07 px; on the real, blurred AprilTag.pgm it moves
  /// poses up to 7 mrad away from ViSP's recorded ones without a better reprojection fit, so
  /// it is off by default (use it on rendered images). Tags with bits under 3 px are skipped.
  bool refine_corners = false;
  /// Sharpening of the decoded bit samples (>= 0).
  double decode_sharpening = 0.25;
  /// libapriltag's contrast floor (0 to 255 grey levels): a 4x4 tile whose neighbourhood
  /// spans less than this is left out of quad detection. 5, libapriltag's default, keeps
  /// dim, low-contrast tags; on a noisy image flat regions exceed it (sensor noise of sigma 2
  /// spans about 12 levels over a 12x12 neighbourhood) and turn into thousands of speckle
  /// clusters that cost most of the detection. The closed loop's noisy renders use 20.
  int min_white_black_diff = 5;
  /// Bit errors corrected when decoding, 0 to 3; unset = automatic: libapriltag's default 2,
  /// but 1 for circle49h12, custom48h12 and standard52h13, whose 2-bit decode tables take
  /// 35 to 75 s and several GiB to build (measured; standard41h12 takes 1 s), and 0 for 16h5,
  /// whose minimum Hamming distance of 5 leaves 2-bit correction with false positives (8 on
  /// visp-images-data's AprilTag.pgm, which holds no 16h5 tag).
  std::optional<int> max_corrected_bits;

  /// The bits corrected for `family` under this config.
  int corrected_bits(TagFamily family) const;

  /// @throws std::invalid_argument "TagDetectorConfig::<field> = <value>. Violated constraint: ..."
  void validate() const;
};

/// One tag found in an image.
struct TagDetection {
  TagFamily family = TagFamily::k36h11;
  int id = -1;
  /// Corners in ViSP's pixel convention (pixel centres at integer coordinates; libapriltag's
  /// own sit at +0.5 px), in libapriltag's order: the tag's bottom-left, bottom-right,
  /// top-right, top-left as printed, i.e. (-s/2,-s/2,0), (s/2,-s/2,0), (s/2,s/2,0), (-s/2,s/2,0)
  /// in ViSP's default tag frame (x right, y up, z out of the face).
  std::array<vpImagePoint, 4> corners;
  /// Centre of the tag (projection of the tag frame origin), same convention.
  vpImagePoint center;
  /// libapriltag's decision margin (mean contrast of the decoded bits; higher is better).
  double decision_margin = 0.0;
  /// Number of bit errors corrected.
  int hamming = 0;
};

/// Sorts detections by family, then id, then centre (row, then column): TagDetector's order.
void sort_detections(std::vector<TagDetection>& detections);

/// Detects AprilTags of the configured families in 8-bit grey images.
///
/// Owns a libapriltag detector and its families. Non-copyable; not thread-safe (one detector
/// per thread). Input: vpImage<unsigned char> (wrapped, not copied). Output: detections sorted
/// by family then id.
class TagDetector {
 public:
  /// @throws std::invalid_argument if `config` is invalid (see TagDetectorConfig::validate).
  explicit TagDetector(TagDetectorConfig config = {});
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;
  TagDetector(TagDetector&&) noexcept;
  TagDetector& operator=(TagDetector&&) noexcept;

  /// Every tag of the configured families in `image`. Images under 8 px a side (before or
  /// after decimation) hold no decodable tag and give none.
  /// @throws std::invalid_argument if the image is empty.
  std::vector<TagDetection> detect(const vpImage<unsigned char>& image);

  /// The tags inside `window` (pixels, clipped to the image), with corners in the whole
  /// image's pixels. The window is not copied. Windows under 8 px a side give none.
  /// @throws std::invalid_argument if the image is empty.
  std::vector<TagDetection> detect(const vpImage<unsigned char>& image, const vpRect& window);

  const TagDetectorConfig& config() const { return config_; }

 private:
  struct FamilyDeleter {
    void (*destroy)(apriltag_family*) = nullptr;
    void operator()(apriltag_family* f) const {
      if (f && destroy) destroy(f);
    }
  };
  struct DetectorDeleter {
    void operator()(apriltag_detector* d) const;
  };

  TagDetectorConfig config_;
  // Families first: the detector refers to them and is destroyed before them.
  std::vector<std::unique_ptr<apriltag_family, FamilyDeleter>> families_;
  std::unique_ptr<apriltag_detector, DetectorDeleter> detector_;
};

}  // namespace vbc::perception
