#pragma once
/// @file
/// A camera frame rendered on demand, region by region. A policy reads a few windows of each
/// frame (tag search windows, CNN crops); on llvmpipe the cost of a frame is its shaded
/// pixels, so rendering only what is read saves most of it. Wherever a region was rendered
/// the image equals Renderer::render()'s, noise included; elsewhere it is 0.

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "vbc/sim/renderer.hpp"

namespace vbc::sim {

class FrameOnDemand {
 public:
  /// Tiles of this many pixels are the unit of rendering: a region is rounded out to them.
  static constexpr int kTilePx = 16;

  FrameOnDemand() = default;  ///< no frame: image() is empty, render() does nothing

  /// The frame (CV_8UC3, BGR). Its buffer stays put for the frame's life, so a cv::Mat header
  /// taken before a render() sees the pixels rendered after it.
  const cv::Mat& image() const { return image_; }
  /// Renders the tiles of `region` (clipped to the image) not yet rendered.
  void render(const cv::Rect& region);
  void render_all() { render(cv::Rect(0, 0, image_.cols, image_.rows)); }
  /// Whether every pixel is rendered.
  bool complete() const;
  /// The fraction of the image rendered so far (0 to 1).
  double rendered_fraction() const;

 private:
  friend class Renderer;
  FrameOnDemand(Renderer& renderer, std::shared_ptr<const std::vector<Visual>> scene, const CameraView& view,
                std::uint64_t noise_frame, cv::Mat image);

  Renderer* renderer_ = nullptr;
  std::shared_ptr<const std::vector<Visual>> scene_;
  CameraView view_;
  std::uint64_t noise_frame_ = 0;
  cv::Mat image_;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<std::uint8_t> done_;  ///< per tile, row-major: rendered
};

}  // namespace vbc::sim
