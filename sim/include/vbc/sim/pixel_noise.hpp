#pragma once
/// @file
/// Camera pixel noise: additive Gaussian noise, rounded to whole grey levels, drawn from a
/// seeded stream. It gives the distribution of rounding N(0, sigma^2) per channel (each level's
/// probability to 2^-16) by a table lookup per pixel, about 15x cheaper than OpenCV's
/// RNG::fill(NORMAL) with its int16 round trip on a 640x480 frame (BENCHMARKS.md "sim").

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace vbc::sim {

class PixelNoise {
 public:
  /// `sigma` in grey levels (>= 0; 0 adds nothing).
  /// @throws std::invalid_argument for a negative or non-finite sigma.
  explicit PixelNoise(double sigma = 0.0, std::uint64_t seed = 1);

  /// Adds the next noise of the stream to every channel of `image` (8-bit, any channels),
  /// saturating at 0 and 255. Same as add_to(image, whole image, take_frame(image)).
  /// @throws std::invalid_argument for an image that is not 8-bit.
  void add_to(cv::Mat& image);

  /// Where the stream stands for a frame of `image`'s size and type, and advances the stream
  /// past it: the frame's noise can then be added region by region, in any order.
  std::uint64_t take_frame(const cv::Mat& image);
  /// Adds to `region` of `image` exactly the noise add_to(image) adds there for the frame at
  /// `frame` (from take_frame): splitmix64 is counter-based, so any pixel's draw is direct.
  /// @throws std::invalid_argument for an image that is not 8-bit.
  void add_to(cv::Mat& image, const cv::Rect& region, std::uint64_t frame) const;
  /// The frame named `key` (for add_to), a function of the seed and the key alone: a loop that
  /// renders some frames only sometimes (a video, a recording, a camera at its policy's rate)
  /// names each by its tick and camera, so no frame's noise depends on how many were drawn
  /// before it. It does not advance the stream.
  std::uint64_t keyed_frame(std::uint64_t key) const;

  double sigma() const { return sigma_; }

  /// The probability of noise value `k` (the integer nearest to a N(0, sigma^2) draw).
  static double level_probability(double sigma, int k);

 private:
  /// Draws of the stream for one image row of `row_bytes`: one per 4 bytes, and one more.
  static std::size_t draws_per_row(std::size_t row_bytes) { return row_bytes / 4 + 1; }

  double sigma_;
  std::uint64_t seed_;
  std::uint64_t state_;
  std::vector<std::int16_t> table_;  ///< 2^16 quantiles of the noise, for 16 random bits
};

}  // namespace vbc::sim
