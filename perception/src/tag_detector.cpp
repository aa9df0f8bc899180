#include "vbc/perception/tag_detector.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include <apriltag/apriltag.h>

#include "apriltag_family_table.hpp"
#include "corner_refinement.hpp"

namespace vbc::perception {
namespace {

// libapriltag puts pixel centres at +0.5 (the top-left pixel spans [0,1]); ViSP at integers.
constexpr double kAprilTagToVispPx = -0.5;
// Smallest image side, before and after decimation, handed to libapriltag.
constexpr unsigned kMinSidePx = 8;

template <typename T>
[[noreturn]] void violated(const char* field, const T& value, const std::string& constraint) {
  std::ostringstream os;
  os << "TagDetectorConfig::" << field << " = " << value << ". Violated constraint: " << constraint;
  throw std::invalid_argument(os.str());
}

// A point of a window whose top-left pixel is (x0, y0) of the image.
vpImagePoint to_visp(const double p[2], int x0, int y0) {
  return vpImagePoint(p[1] + y0 + kAprilTagToVispPx, p[0] + x0 + kAprilTagToVispPx);  // (i=v, j=u)
}

// Intersection of the quad's diagonals (the projection of the tag centre); `fallback` when
// they are parallel.
vpImagePoint diagonal_intersection(const std::array<vpImagePoint, 4>& c, const vpImagePoint& fallback) {
  const double x1 = c[0].get_u(), y1 = c[0].get_v(), x2 = c[2].get_u(), y2 = c[2].get_v();
  const double x3 = c[1].get_u(), y3 = c[1].get_v(), x4 = c[3].get_u(), y4 = c[3].get_v();
  const double den = (x1 - x2) * (y3 - y4) - (y1 - y2) * (x3 - x4);
  if (std::abs(den) < 1e-9) return fallback;
  const double t = ((x1 - x3) * (y3 - y4) - (y1 - y3) * (x3 - x4)) / den;
  vpImagePoint p;
  p.set_uv(x1 + t * (x2 - x1), y1 + t * (y2 - y1));
  return p;
}

}  // namespace

void TagDetectorConfig::validate() const {
  if (families.empty()) violated("families", "[]", "at least one family");
  std::set<TagFamily> seen;
  for (const auto f : families) {
    if (!seen.insert(f).second) {
      violated("families", family_name(f), "each family at most once");
    }
  }
  if (!(quad_decimate >= 1.0)) violated("quad_decimate", quad_decimate, "quad_decimate >= 1");
  if (threads < 1) violated("threads", threads, "threads >= 1");
  if (!(quad_sigma > -10.0 && quad_sigma <= 10.0)) {
    violated("quad_sigma", quad_sigma, "-10 < quad_sigma <= 10");
  }
  if (!(decode_sharpening >= 0.0)) {
    violated("decode_sharpening", decode_sharpening, "decode_sharpening >= 0");
  }
  if (min_white_black_diff < 0 || min_white_black_diff > 255) {
    violated("min_white_black_diff", min_white_black_diff, "0 <= min_white_black_diff <= 255");
  }
  if (max_corrected_bits && (*max_corrected_bits < 0 || *max_corrected_bits > 3)) {
    violated("max_corrected_bits", *max_corrected_bits, "0 <= max_corrected_bits <= 3");
  }
}

int TagDetectorConfig::corrected_bits(TagFamily family) const {
  if (max_corrected_bits) return *max_corrected_bits;
  switch (family) {
    case TagFamily::k16h5: return 0;
    case TagFamily::kCircle49h12:
    case TagFamily::kCustom48h12:
    case TagFamily::kStandard52h13: return 1;
    default: return 2;
  }
}

void TagDetector::DetectorDeleter::operator()(apriltag_detector* d) const {
  if (d) apriltag_detector_destroy(d);
}

TagDetector::TagDetector(TagDetectorConfig config) : config_(std::move(config)) {
  config_.validate();
  detector_.reset(apriltag_detector_create());
  if (!detector_) throw std::runtime_error("TagDetector: apriltag_detector_create failed");
  detector_->quad_decimate = static_cast<float>(config_.quad_decimate);
  detector_->nthreads = config_.threads;
  detector_->quad_sigma = static_cast<float>(config_.quad_sigma);
  detector_->refine_edges = config_.refine_edges;
  detector_->decode_sharpening = config_.decode_sharpening;
  detector_->qtp.min_white_black_diff = config_.min_white_black_diff;
  for (const auto family : config_.families) {
    const auto fns = internal::apriltag_family_functions(family);
    families_.emplace_back(fns.create(), FamilyDeleter{fns.destroy});
    if (!families_.back()) {
      throw std::runtime_error("TagDetector: cannot create family " +
                               std::string(family_name(family)));
    }
    apriltag_detector_add_family_bits(detector_.get(), families_.back().get(),
                                      config_.corrected_bits(family));
  }
}

TagDetector::~TagDetector() = default;
TagDetector::TagDetector(TagDetector&&) noexcept = default;
TagDetector& TagDetector::operator=(TagDetector&&) noexcept = default;

std::vector<TagDetection> TagDetector::detect(const vpImage<unsigned char>& image) {
  return detect(image, vpRect(0, 0, image.getWidth(), image.getHeight()));
}

std::vector<TagDetection> TagDetector::detect(const vpImage<unsigned char>& image, const vpRect& window) {
  if (image.getWidth() == 0 || image.getHeight() == 0 || image.bitmap == nullptr) {
    throw std::invalid_argument("TagDetector::detect: empty image (" +
                                std::to_string(image.getWidth()) + "x" +
                                std::to_string(image.getHeight()) + ")");
  }
  // The window in whole pixels, clipped to the image.
  const int x0 = std::clamp(static_cast<int>(std::floor(window.getLeft())), 0, static_cast<int>(image.getWidth()));
  const int y0 = std::clamp(static_cast<int>(std::floor(window.getTop())), 0, static_cast<int>(image.getHeight()));
  const int x1 = std::clamp(static_cast<int>(std::ceil(window.getLeft() + window.getWidth())), x0,
                            static_cast<int>(image.getWidth()));
  const int y1 = std::clamp(static_cast<int>(std::ceil(window.getTop() + window.getHeight())), y0,
                            static_cast<int>(image.getHeight()));
  const int w = x1 - x0, h = y1 - y0;
  // libapriltag 3.3 crashes on images of a few pixels (after decimation); none of them can
  // hold a decodable tag anyway.
  const double decimated_side = std::min(w, h) / config_.quad_decimate;
  if (std::min(w, h) < static_cast<int>(kMinSidePx) || decimated_side < kMinSidePx) return {};
  // vpImage rows are contiguous (stride = width): the window is the same buffer with the
  // image's stride. libapriltag reads the buffer only (it copies before blurring or
  // decimating), so the const_cast is safe.
  image_u8_t wrapped{w, h, static_cast<int32_t>(image.getWidth()),
                     const_cast<uint8_t*>(image.bitmap) + static_cast<std::size_t>(y0) * image.getWidth() +
                         static_cast<std::size_t>(x0)};
  zarray_t* raw = apriltag_detector_detect(detector_.get(), &wrapped);
  std::unique_ptr<zarray_t, void (*)(zarray_t*)> detections(raw, apriltag_detections_destroy);

  std::vector<TagDetection> out;
  out.reserve(static_cast<std::size_t>(zarray_size(raw)));
  for (int k = 0; k < zarray_size(raw); ++k) {
    apriltag_detection_t* det = nullptr;
    zarray_get(raw, k, &det);
    TagDetection d;
    for (std::size_t f = 0; f < families_.size(); ++f) {
      if (families_[f].get() == det->family) d.family = config_.families[f];
    }
    d.id = det->id;
    for (int c = 0; c < 4; ++c) d.corners[static_cast<std::size_t>(c)] = to_visp(det->p[c], x0, y0);
    d.center = to_visp(det->c, x0, y0);
    d.decision_margin = det->decision_margin;
    d.hamming = det->hamming;
    if (config_.refine_corners) {
      const int black_bits = static_cast<int>(
          std::lround(black_square_fraction(d.family) * total_width_bits(d.family)));
      if (internal::refine_tag_corners(image, d.corners, black_bits)) {
        // The centre is the intersection of the diagonals (perspective-exact).
        d.center = diagonal_intersection(d.corners, d.center);
      }
    }
    out.push_back(d);
  }
  // libapriltag's order depends on threading; make it deterministic.
  sort_detections(out);
  return out;
}

void sort_detections(std::vector<TagDetection>& detections) {
  std::sort(detections.begin(), detections.end(), [](const TagDetection& a, const TagDetection& b) {
    if (a.family != b.family) return a.family < b.family;
    if (a.id != b.id) return a.id < b.id;
    if (a.center.get_v() != b.center.get_v()) return a.center.get_v() < b.center.get_v();
    return a.center.get_u() < b.center.get_u();
  });
}

}  // namespace vbc::perception
