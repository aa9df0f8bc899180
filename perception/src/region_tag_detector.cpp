#include "vbc/perception/region_tag_detector.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vbc::perception {
namespace {

// Window corners snap to this grid: libapriltag's 4 px threshold tiles (of the decimated
// image, so 4 x decimate full pixels) then fall where they fall in the full frame.
int grid_px(double quad_decimate) { return 4 * static_cast<int>(std::ceil(quad_decimate)); }

template <typename T>
[[noreturn]] void violated(const char* field, const T& value, const std::string& constraint) {
  std::ostringstream os;
  os << "RegionSearchConfig::" << field << " = " << value << ". Violated constraint: " << constraint;
  throw std::invalid_argument(os.str());
}

bool same_tag(const TagDetection& a, const TagDetection& b) { return a.family == b.family && a.id == b.id; }

bool overlap(const vpRect& a, const vpRect& b) {
  return a.getLeft() < b.getRight() && b.getLeft() < a.getRight() && a.getTop() < b.getBottom() &&
         b.getTop() < a.getBottom();
}

vpRect merged(const vpRect& a, const vpRect& b) {
  const double l = std::min(a.getLeft(), b.getLeft()), t = std::min(a.getTop(), b.getTop());
  return vpRect(l, t, std::max(a.getRight(), b.getRight()) - l, std::max(a.getBottom(), b.getBottom()) - t);
}

}  // namespace

void RegionSearchConfig::validate() const {
  if (full_search_every < 1) violated("full_search_every", full_search_every, "full_search_every >= 1");
  if (!(margin_fraction >= 0)) violated("margin_fraction", margin_fraction, "margin_fraction >= 0");
  if (margin_px < 16) violated("margin_px", margin_px, "margin_px >= 16");
  if (keep_lost_calls < 0) violated("keep_lost_calls", keep_lost_calls, "keep_lost_calls >= 0");
  if (!(max_window_fraction > 0 && max_window_fraction <= 1)) {
    violated("max_window_fraction", max_window_fraction, "0 < max_window_fraction <= 1");
  }
}

RegionTagDetector::RegionTagDetector(TagDetectorConfig detector, RegionSearchConfig search)
    : detector_(std::move(detector)), search_(search) {
  search_.validate();
}

void RegionTagDetector::reset() {
  known_.clear();
  windows_.clear();
  calls_ = 0;
  full_next_ = false;
}

std::vector<vpRect> RegionTagDetector::windows_for(unsigned width, unsigned height) const {
  const int grid = grid_px(detector_.config().quad_decimate);
  std::vector<vpRect> windows;
  for (const Known& k : known_) {
    double l = k.last.corners[0].get_u(), r = l, t = k.last.corners[0].get_v(), b = t;
    for (const vpImagePoint& p : k.last.corners) {
      l = std::min(l, p.get_u());
      r = std::max(r, p.get_u());
      t = std::min(t, p.get_v());
      b = std::max(b, p.get_v());
    }
    const double m = std::max<double>(search_.margin_px, search_.margin_fraction * std::max(r - l, b - t));
    // Grid-aligned, clipped to the image.
    const double x0 = std::max(0.0, std::floor((l - m) / grid) * grid);
    const double y0 = std::max(0.0, std::floor((t - m) / grid) * grid);
    const double x1 = std::min<double>(width, std::ceil((r + m) / grid) * grid);
    const double y1 = std::min<double>(height, std::ceil((b + m) / grid) * grid);
    if (x1 > x0 && y1 > y0) windows.emplace_back(x0, y0, x1 - x0, y1 - y0);
  }
  // Overlapping windows become their union, so no tag is found twice or cut by a border.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < windows.size() && !changed; ++i) {
      for (std::size_t j = i + 1; j < windows.size() && !changed; ++j) {
        if (overlap(windows[i], windows[j])) {
          windows[i] = merged(windows[i], windows[j]);
          windows.erase(windows.begin() + static_cast<std::ptrdiff_t>(j));
          changed = true;
        }
      }
    }
  }
  return windows;
}

std::optional<std::vector<vpRect>> RegionTagDetector::next_windows(unsigned width, unsigned height) const {
  if (width != width_ || height != height_ || known_.empty() || calls_ % search_.full_search_every == 0 ||
      full_next_) {
    return std::nullopt;
  }
  std::vector<vpRect> windows = windows_for(width, height);
  double area = 0;
  for (const vpRect& w : windows) area += w.getWidth() * w.getHeight();
  if (area > search_.max_window_fraction * width * height) return std::nullopt;  // too large
  return windows;
}

std::vector<TagDetection> RegionTagDetector::detect(const vpImage<unsigned char>& image) {
  if (image.getWidth() != width_ || image.getHeight() != height_) {
    reset();  // another stream, or a resized one: the old places mean nothing
    width_ = image.getWidth();
    height_ = image.getHeight();
  }
  std::optional<std::vector<vpRect>> planned = next_windows(image.getWidth(), image.getHeight());
  const bool full = !planned;
  windows_ = planned ? std::move(*planned) : std::vector<vpRect>{};  // none when full
  ++calls_;
  std::vector<TagDetection> found;
  if (full) {
    found = detector_.detect(image);
  } else {
    for (const vpRect& w : windows_) {
      std::vector<TagDetection> in = detector_.detect(image, w);
      found.insert(found.end(), in.begin(), in.end());
    }
    sort_detections(found);
  }
  last_full_ = full;

  // Remember where each tag is; a full search forgets those it did not find.
  for (Known& k : known_) ++k.missed;
  for (const TagDetection& d : found) {
    auto it = std::find_if(known_.begin(), known_.end(), [&](const Known& k) { return same_tag(k.last, d); });
    if (it == known_.end()) {
      known_.push_back({d, 0});
    } else {
      it->last = d;
      it->missed = 0;
    }
  }
  full_next_ = !full && search_.full_search_after_miss &&
               std::any_of(known_.begin(), known_.end(), [](const Known& k) { return k.missed > 0; });
  known_.erase(std::remove_if(known_.begin(), known_.end(),
                              [&](const Known& k) {
                                return (full && k.missed > 0) || k.missed > search_.keep_lost_calls;
                              }),
               known_.end());
  return found;
}

}  // namespace vbc::perception
