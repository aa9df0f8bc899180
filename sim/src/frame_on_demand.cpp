#include "vbc/sim/frame_on_demand.hpp"

#include <algorithm>

namespace vbc::sim {

FrameOnDemand::FrameOnDemand(Renderer& renderer, std::shared_ptr<const std::vector<Visual>> scene,
                             const CameraView& view, std::uint64_t noise_frame, cv::Mat image)
    : renderer_(&renderer),
      scene_(std::move(scene)),
      view_(view),
      noise_frame_(noise_frame),
      image_(std::move(image)),
      tiles_x_((image_.cols + kTilePx - 1) / kTilePx),
      tiles_y_((image_.rows + kTilePx - 1) / kTilePx),
      done_(static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_), 0) {}

void FrameOnDemand::render(const cv::Rect& region) {
  const cv::Rect r = region & cv::Rect(0, 0, image_.cols, image_.rows);
  if (renderer_ == nullptr || r.empty()) return;
  const int tx0 = r.x / kTilePx, tx1 = (r.br().x + kTilePx - 1) / kTilePx;
  const int ty0 = r.y / kTilePx, ty1 = (r.br().y + kTilePx - 1) / kTilePx;
  // The missing tiles as rectangles: runs along each tile row, stacked while the next row
  // has the same run. Fewer, larger passes: each pass re-issues every draw call.
  struct Run {
    int x0, x1, y0, y1;  // tiles [x0, x1) x [y0, y1)
  };
  std::vector<Run> open, closed;
  for (int ty = ty0; ty < ty1; ++ty) {
    std::vector<Run> row;
    for (int tx = tx0; tx < tx1;) {
      if (done_[static_cast<std::size_t>(ty * tiles_x_ + tx)]) {
        ++tx;
        continue;
      }
      const int start = tx;
      while (tx < tx1 && !done_[static_cast<std::size_t>(ty * tiles_x_ + tx)]) ++tx;
      row.push_back({start, tx, ty, ty + 1});
    }
    std::vector<Run> next;
    for (Run& run : row) {
      auto above = std::find_if(open.begin(), open.end(), [&](const Run& o) { return o.x0 == run.x0 && o.x1 == run.x1; });
      if (above != open.end()) {
        above->y1 = ty + 1;
        next.push_back(*above);
        open.erase(above);
      } else {
        next.push_back(run);
      }
    }
    closed.insert(closed.end(), open.begin(), open.end());
    open = std::move(next);
  }
  closed.insert(closed.end(), open.begin(), open.end());
  for (const Run& run : closed) {
    const cv::Rect px = cv::Rect(run.x0 * kTilePx, run.y0 * kTilePx, (run.x1 - run.x0) * kTilePx,
                                 (run.y1 - run.y0) * kTilePx) &
                        cv::Rect(0, 0, image_.cols, image_.rows);
    renderer_->render_region(*scene_, view_, px, noise_frame_, image_);
    for (int ty = run.y0; ty < run.y1; ++ty) {
      std::fill_n(done_.begin() + ty * tiles_x_ + run.x0, run.x1 - run.x0, std::uint8_t{1});
    }
  }
}

bool FrameOnDemand::complete() const {
  return std::all_of(done_.begin(), done_.end(), [](std::uint8_t d) { return d != 0; });
}

double FrameOnDemand::rendered_fraction() const {
  if (done_.empty()) return 0.0;
  double px = 0;
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      if (!done_[static_cast<std::size_t>(ty * tiles_x_ + tx)]) continue;
      px += double(std::min(kTilePx, image_.cols - tx * kTilePx)) * std::min(kTilePx, image_.rows - ty * kTilePx);
    }
  }
  return px / (double(image_.cols) * image_.rows);
}

}  // namespace vbc::sim
