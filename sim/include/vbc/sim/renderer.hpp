#pragma once
/// @file
/// Offscreen OpenGL renderer (3.3 core through EGL, surfaceless: Mesa's llvmpipe on a CPU
/// machine, the GPU's EGL device elsewhere; no X server, no window). Draws Visuals with
/// simple Lambert lighting and textures (tags, table) from any number of cameras, each given
/// as vpCameraParameters and a pose. EGL and GL types stay in the implementation.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/sim/visual.hpp"

namespace vbc::sim {

/// Lighting, background and image noise: the renderer's randomisation hooks (set a new
/// config per episode with Renderer::set_config).
struct RenderConfig {
  /// Direction the light travels, in the world (normalised internally; must not be zero).
  std::array<double, 3> light_direction = {-0.3, -0.2, -1.0};
  double ambient = 0.4;  ///< ambient light level in [0, 1]
  double diffuse = 0.6;  ///< diffuse (Lambert) light level in [0, 1]
  Rgb background = {0.80, 0.84, 0.90};
  double noise_sigma = 0.0;  ///< std. dev. of additive Gaussian pixel noise, in grey levels
  std::uint64_t noise_seed = 1;  ///< seed of the noise sequence (deterministic per seed)
  /// Multisample anti-aliasing samples (1 = off). Off by default: 4x costs 2.3x the render
  /// time on llvmpipe (BENCHMARKS.md), which a GPU would not notice.
  int samples = 1;
  /// Near plane [m]. 3 cm keeps the wrist camera's own housing (its link's visual, which
  /// surrounds the camera origin) out of its image; nothing it must see is nearer.
  double near_clip = 0.03;
  double far_clip = 10.0;    ///< [m]

  /// @throws std::invalid_argument "RenderConfig::ambient = -1. Violated constraint: ..."
  void validate() const;
};

/// One camera: intrinsics (pinhole; distortion is not rendered), image size and pose.
struct CameraView {
  vpCameraParameters cam;
  unsigned width = 640;
  unsigned height = 480;
  vpHomogeneousMatrix w_M_c;  ///< ViSP camera frame: x right, y down, z optical axis
};

class FrameOnDemand;  // frame_on_demand.hpp

/// The renderer. Owns an EGL display and GL context; not copyable; one thread at a time.
class Renderer {
 public:
  /// @throws std::runtime_error when no EGL display with OpenGL 3.3 core can be opened (the
  /// message says which step failed); std::invalid_argument for an invalid config.
  explicit Renderer(RenderConfig config = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderConfig& config() const;
  /// Replaces lighting / noise settings (restarts the noise sequence at its seed).
  void set_config(const RenderConfig& config);

  /// Draws `scene` as seen by `view`. Pixel (u, v) of the result is where vpCameraParameters
  /// projects a point (ViSP convention: pixel centres at integer coordinates).
  /// @param[out] depth  if not null: CV_32FC1 depth along the optical axis [m], 0 where
  ///                    nothing was drawn
  /// @param noise_key  unset: the next frame of the noise sequence; set: the noise of the
  ///                    frame of this key (PixelNoise::keyed_frame), whatever was rendered
  ///                    before
  /// @return CV_8UC3 image in OpenCV's BGR channel order
  /// @throws std::invalid_argument for a zero image size or invalid intrinsics
  cv::Mat render(const std::vector<Visual>& scene, const CameraView& view,
                 cv::Mat* depth = nullptr, std::optional<std::uint64_t> noise_key = std::nullopt);

  /// Starts a frame that is rendered region by region, as its reader asks (FrameOnDemand):
  /// pixels equal render()'s, noise included, wherever it is rendered. It takes the frame's
  /// noise now, so the frames after it are those render() would give.
  /// @throws std::invalid_argument for a zero image size or invalid intrinsics
  /// `noise_key` as for render().
  FrameOnDemand begin_frame(std::shared_ptr<const std::vector<Visual>> scene, const CameraView& view,
                            std::optional<std::uint64_t> noise_key = std::nullopt);

  /// "OpenGL renderer string (version)" of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string gl_renderer() const;

 private:
  friend class FrameOnDemand;  // frame_on_demand.hpp
  /// Draws `region` of the frame into the same pixels of `bgr`, with the noise of `noise_frame`.
  void render_region(const std::vector<Visual>& scene, const CameraView& view, const cv::Rect& region,
                     std::uint64_t noise_frame, cv::Mat& bgr);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbc::sim
