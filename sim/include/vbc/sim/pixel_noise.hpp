#pragma once
/// @file
/// Camera pixel noise: additive Gaussian noise, rounded to whole grey levels, drawn from a
/// seeded stream. It gives the distribution of rounding N(0, sigma^2) per channel (each level's
/// probability to 2^-16) by a table lookup per pixel, about 15x cheaper than OpenCV's
/// RNG::fill(NORMAL) with its int16 round trip on a 640x480 frame (BENCHMARKS.md "sim").

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace vbc::sim {

class PixelNoise {
 public:
  /// `sigma` in grey levels (>= 0; 0 adds nothing).
  /// @throws std::invalid_argument for a negative or non-finite sigma.
  explicit PixelNoise(double sigma = 0.0, std::uint64_t seed = 1);

  /// Adds the next noise of the stream to every channel of `image` (8-bit, any channels),
  /// saturating at 0 and 255.
  /// @throws std::invalid_argument for an image that is not 8-bit.
  void add_to(cv::Mat& image);

  double sigma() const { return sigma_; }

  /// The probability of noise value `k` (the integer nearest to a N(0, sigma^2) draw).
  static double level_probability(double sigma, int k);

 private:
  std::uint64_t next();

  double sigma_;
  std::uint64_t state_;
  std::vector<std::int16_t> table_;  ///< 2^16 quantiles of the noise, for 16 random bits
};

}  // namespace vbc::sim
