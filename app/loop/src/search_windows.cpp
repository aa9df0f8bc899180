#include "vbc/app/loop/search_windows.hpp"

#include <cmath>

#include "vbc/app/io/frame_source.hpp"

namespace vbc::app {

void need_search_windows(const Observation& obs, std::size_t camera,
                         const perception::RegionTagDetector& detector) {
  if (camera >= obs.frames.size() || obs.frames[camera] == nullptr) return;
  const cv::Mat& image = obs.frames[camera]->image();
  const auto windows = detector.next_windows(unsigned(image.cols), unsigned(image.rows));
  if (!windows) {
    obs.need_all(camera);
    return;
  }
  for (const vpRect& w : *windows) {
    const int x0 = int(std::floor(w.getLeft())), y0 = int(std::floor(w.getTop()));
    const int x1 = int(std::ceil(w.getLeft() + w.getWidth())), y1 = int(std::ceil(w.getTop() + w.getHeight()));
    obs.need(camera, cv::Rect(x0, y0, x1 - x0, y1 - y0));
  }
}

bool detect_tags(const Observation& obs, std::size_t camera, perception::RegionTagDetector& detector,
                 FrameHold& hold, const char* stage, std::vector<perception::TagDetection>* tags) {
  const bool delivered = camera < obs.images.size() && !obs.images[camera].empty();
  if (delivered) {
    need_search_windows(obs, camera, detector);
    ScopedStage timed(obs.profile, stage);
    *tags = detector.detect(to_grey(obs.images[camera]));
  }
  return hold.update(delivered, *tags);
}

}  // namespace vbc::app
