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

// splitmix64 (Steele, Lea, Flood 2014): a fast, well-mixed 64-bit stream from any seed. The
// n-th number after state s mixes s + n * golden, so any draw is computed directly.
constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ull;

std::uint64_t splitmix64(std::uint64_t state) {
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

double PixelNoise::level_probability(double sigma, int k) {
  if (sigma <= 0) return k == 0 ? 1.0 : 0.0;
  return normal_cdf(k + 0.5, sigma) - normal_cdf(k - 0.5, sigma);
}

PixelNoise::PixelNoise(double sigma, std::uint64_t seed) : sigma_(sigma), seed_(seed), state_(seed) {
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

std::uint64_t PixelNoise::take_frame(const cv::Mat& image) {
  const std::uint64_t frame = state_;
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * image.elemSize();
  state_ += kGolden * static_cast<std::uint64_t>(image.rows) * draws_per_row(row_bytes);
  return frame;
}

std::uint64_t PixelNoise::keyed_frame(std::uint64_t key) const {
  // A well-mixed start per key: two frames' counters overlap with a probability of about
  // (draws per frame) / 2^64.
  return splitmix64(seed_ ^ splitmix64(key * kGolden + kGolden));
}

void PixelNoise::add_to(cv::Mat& image) {
  const std::uint64_t frame = take_frame(image);
  add_to(image, cv::Rect(0, 0, image.cols, image.rows), frame);
}

void PixelNoise::add_to(cv::Mat& image, const cv::Rect& region, std::uint64_t frame) const {
  if (image.depth() != CV_8U) {
    throw std::invalid_argument("PixelNoise::add_to: image depth " + std::to_string(image.depth()) +
                                ". Violated constraint: 8-bit (CV_8U)");
  }
  const cv::Rect r = region & cv::Rect(0, 0, image.cols, image.rows);
  if (sigma_ == 0 || r.empty()) return;
  const std::int16_t* table = table_.data();
  const std::size_t pixel = image.elemSize();
  const std::size_t row_draws = draws_per_row(static_cast<std::size_t>(image.cols) * pixel);
  const std::size_t b0 = static_cast<std::size_t>(r.x) * pixel, b1 = static_cast<std::size_t>(r.br().x) * pixel;
  for (int y = r.y; y < r.br().y; ++y) {
    std::uint8_t* p = image.ptr<std::uint8_t>(y);
    // Byte i of the row takes 16 bits (lane i % 4) of the row's draw i / 4.
    const std::uint64_t row = frame + kGolden * (static_cast<std::uint64_t>(y) * row_draws + 1);
    std::size_t i = b0;
    std::uint64_t bits = splitmix64(row + kGolden * (i / 4)) >> (16 * (i % 4));
    for (; i < b1; ++i) {
      if (i % 4 == 0) bits = splitmix64(row + kGolden * (i / 4));
      p[i] = static_cast<std::uint8_t>(std::clamp(p[i] + table[bits & 0xFFFF], 0, 255));
      bits >>= 16;
    }
  }
}

}  // namespace vbc::sim
