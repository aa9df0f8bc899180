#include "vbc/sim/pixel_noise.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vbc::sim {
namespace {

constexpr int kTableSize = 1 << 16;

// P(X < x) for X ~ N(0, sigma^2).
double normal_cdf(double x, double sigma) { return 0.5 * std::erfc(-x / (sigma * std::sqrt(2.0))); }

}  // namespace

double PixelNoise::level_probability(double sigma, int k) {
  if (sigma <= 0) return k == 0 ? 1.0 : 0.0;
  return normal_cdf(k + 0.5, sigma) - normal_cdf(k - 0.5, sigma);
}

PixelNoise::PixelNoise(double sigma, std::uint64_t seed) : sigma_(sigma), state_(seed) {
  if (!(sigma >= 0) || !std::isfinite(sigma)) {
    throw std::invalid_argument("PixelNoise: sigma = " + std::to_string(sigma) +
                                ". Violated constraint: sigma >= 0, finite");
  }
  if (sigma == 0) return;
  // Entry u holds the level whose probability interval contains the quantile (u + 0.5) / 2^16:
  // inverse-CDF sampling of the rounded Gaussian, walking the levels upwards.
  table_.resize(kTableSize);
  int k = static_cast<int>(std::floor(-12 * sigma));
  double upper = normal_cdf(k + 0.5, sigma);
  for (int u = 0; u < kTableSize; ++u) {
    const double p = (u + 0.5) / kTableSize;
    while (upper < p) upper = normal_cdf(++k + 0.5, sigma);
    table_[static_cast<std::size_t>(u)] = static_cast<std::int16_t>(
        std::clamp(k, int(std::numeric_limits<std::int16_t>::min()), int(std::numeric_limits<std::int16_t>::max())));
  }
}

// splitmix64 (Steele, Lea, Flood 2014): a fast, well-mixed 64-bit stream from any seed.
std::uint64_t PixelNoise::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

void PixelNoise::add_to(cv::Mat& image) {
  if (image.depth() != CV_8U) {
    throw std::invalid_argument("PixelNoise::add_to: image depth " + std::to_string(image.depth()) +
                                ". Violated constraint: 8-bit (CV_8U)");
  }
  if (sigma_ == 0 || image.empty()) return;
  const std::int16_t* table = table_.data();
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * image.elemSize();
  for (int y = 0; y < image.rows; ++y) {
    std::uint8_t* p = image.ptr<std::uint8_t>(y);
    std::size_t i = 0;
    for (; i + 4 <= row_bytes; i += 4) {  // four 16-bit draws per 64-bit number
      std::uint64_t r = next();
      for (int b = 0; b < 4; ++b, r >>= 16) {
        const int v = p[i + b] + table[r & 0xFFFF];
        p[i + b] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
      }
    }
    for (std::uint64_t r = next(); i < row_bytes; ++i, r >>= 16) {
      p[i] = static_cast<std::uint8_t>(std::clamp(p[i] + table[r & 0xFFFF], 0, 255));
    }
  }
}

}  // namespace vbc::sim
