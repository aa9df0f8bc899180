#include "vbc/sim/pixel_noise.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>
#include <cmath>
#include <map>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace vbc::sim {
namespace {

// The expectation is the analytic one: rounding a N(0, sigma^2) draw gives level k with
// probability Phi((k + 1/2) / sigma) - Phi((k - 1/2) / sigma).
TEST(PixelNoise, LevelsFollowTheRoundedGaussian) {
  for (const double sigma : {0.7, 2.0, 5.0}) {
    PixelNoise noise(sigma, 42);
    cv::Mat image(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
    noise.add_to(image);
    std::map<int, double> count;
    double sum = 0, sum2 = 0;
    const double n = double(image.total() * image.channels());
    for (auto it = image.begin<cv::Vec3b>(); it != image.end<cv::Vec3b>(); ++it) {
      for (int c = 0; c < 3; ++c) {
        const int k = (*it)[c] - 128;
        ++count[k];
        sum += k;
        sum2 += double(k) * k;
      }
    }
    for (int k = -4; k <= 4; ++k) {
      const double p = PixelNoise::level_probability(sigma, k);
      // Five standard errors of a binomial share, plus the table's 2^-16 resolution.
      const double tolerance = 5 * std::sqrt(p * (1 - p) / n) + 1.0 / 65536;
      EXPECT_NEAR(count[k] / n, p, tolerance) << "sigma " << sigma << " level " << k;
    }
    const double mean = sum / n;
    EXPECT_NEAR(mean, 0.0, 0.01) << sigma;
    double variance = 0;  // of the rounded Gaussian, from its level probabilities
    for (int k = -60; k <= 60; ++k) variance += double(k) * k * PixelNoise::level_probability(sigma, k);
    EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), std::sqrt(variance), 0.01 * sigma) << sigma;
    EXPECT_NEAR(variance, sigma * sigma + 1.0 / 12, 0.02) << sigma;  // Sheppard's correction
  }
}

TEST(PixelNoise, LevelProbabilitiesSumToOne) {
  double total = 0;
  for (int k = -40; k <= 40; ++k) total += PixelNoise::level_probability(3.0, k);
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_EQ(PixelNoise::level_probability(0.0, 0), 1.0);
  EXPECT_EQ(PixelNoise::level_probability(0.0, 1), 0.0);
}

TEST(PixelNoise, SaturatesAtBlackAndWhite) {
  PixelNoise noise(4.0, 7);
  cv::Mat black(100, 100, CV_8UC1, cv::Scalar(0)), white(100, 100, CV_8UC1, cv::Scalar(255));
  noise.add_to(black);
  noise.add_to(white);
  // Half the draws are negative: clipped to 0, the mean of max(0, X) is sigma / sqrt(2 pi).
  EXPECT_NEAR(cv::mean(black)[0], 4.0 / std::sqrt(2 * M_PI), 0.1);
  EXPECT_NEAR(255 - cv::mean(white)[0], 4.0 / std::sqrt(2 * M_PI), 0.1);
}

TEST(PixelNoise, TheSameSeedGivesTheSameStreamAndFramesDiffer) {
  PixelNoise a(2.0, 5), b(2.0, 5), c(2.0, 6);
  cv::Mat fa(48, 64, CV_8UC3, cv::Scalar(90, 100, 110));
  cv::Mat fb = fa.clone(), fc = fa.clone(), first;
  a.add_to(fa);
  b.add_to(fb);
  c.add_to(fc);
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa, fc, cv::NORM_L1), 0.0);
  first = fa.clone();
  fa.setTo(cv::Scalar(90, 100, 110));
  a.add_to(fa);  // the stream goes on: the next frame's noise is new
  EXPECT_GT(cv::norm(fa, first, cv::NORM_L1), 0.0);
}

TEST(PixelNoise, ZeroSigmaLeavesTheImageAndBadInputIsRefused) {
  PixelNoise none(0.0, 1);
  cv::Mat image(10, 13, CV_8UC3, cv::Scalar(1, 2, 3)), copy = image.clone();
  none.add_to(image);
  EXPECT_EQ(cv::norm(image, copy, cv::NORM_INF), 0.0);
  EXPECT_THROW(PixelNoise(-1.0, 1), std::invalid_argument);
  EXPECT_THROW(PixelNoise(std::nan(""), 1), std::invalid_argument);
  PixelNoise some(1.0, 1);
  cv::Mat floats(4, 4, CV_32FC1, cv::Scalar(0));
  EXPECT_THROW(some.add_to(floats), std::invalid_argument);
  // Odd row lengths (13 x 3 bytes) are covered to the last byte.
  cv::Mat odd(50, 13, CV_8UC3, cv::Scalar(128, 128, 128));
  some.add_to(odd);
  cv::Mat last_column = odd.col(12).clone().reshape(1);
  EXPECT_GT(cv::norm(last_column - 128, cv::NORM_L1) + cv::norm(128 - last_column, cv::NORM_L1), 0.0);
}


// A second implementation, sequential, as PixelNoise was first written: splitmix64 drawn in
// order, four 16-bit draws per number, each row starting a new number and drawing one more
// after its last byte; each draw indexes the inverse-CDF table of the rounded Gaussian.
struct SequentialNoise {
  std::uint64_t state;
  std::vector<int> table;
  SequentialNoise(double sigma, std::uint64_t seed) : state(seed), table(1 << 16) {
    auto cdf = [sigma](double x) { return 0.5 * std::erfc(-x / (sigma * std::sqrt(2.0))); };
    int k = static_cast<int>(std::floor(-12 * sigma));
    double upper = cdf(k + 0.5);
    for (int u = 0; u < (1 << 16); ++u) {
      while (upper < (u + 0.5) / (1 << 16)) upper = cdf(++k + 0.5);
      table[std::size_t(u)] = k;
    }
  }
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  void add_to(cv::Mat& image) {
    const std::size_t row_bytes = std::size_t(image.cols) * image.elemSize();
    for (int y = 0; y < image.rows; ++y) {
      std::uint8_t* p = image.ptr<std::uint8_t>(y);
      std::size_t i = 0;
      for (; i + 4 <= row_bytes; i += 4) {
        std::uint64_t r = next();
        for (int b = 0; b < 4; ++b, r >>= 16) p[i + b] = std::uint8_t(std::clamp(p[i + b] + table[r & 0xFFFF], 0, 255));
      }
      for (std::uint64_t r = next(); i < row_bytes; ++i, r >>= 16) {
        p[i] = std::uint8_t(std::clamp(p[i] + table[r & 0xFFFF], 0, 255));
      }
    }
  }
};

TEST(PixelNoise, FramesEqualTheSequentialDefinition) {
  for (const cv::Size size : {cv::Size(64, 48), cv::Size(13, 7), cv::Size(320, 240)}) {
    PixelNoise noise(2.0, 77);
    SequentialNoise reference(2.0, 77);
    for (int f = 0; f < 3; ++f) {
      cv::Mat a(size, CV_8UC3, cv::Scalar(128, 60, 250)), b = a.clone();
      noise.add_to(a);
      reference.add_to(b);
      EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << size << " frame " << f;
    }
  }
}

TEST(PixelNoise, RegionsInAnyOrderGetTheWholeFramesNoise) {
  for (const cv::Size size : {cv::Size(64, 48), cv::Size(13, 7)}) {
    PixelNoise whole(2.0, 9), parts(2.0, 9);
    cv::Mat expected(size, CV_8UC3, cv::Scalar(90, 128, 200)), got = expected.clone();
    cv::Mat untouched = got.clone();
    whole.add_to(expected);
    const std::uint64_t frame = parts.take_frame(got);
    // Overlap-free regions, out of order, with odd widths and edges.
    const std::vector<cv::Rect> regions = {cv::Rect(5, 3, 7, 4), cv::Rect(0, 0, size.width, 3),
                                           cv::Rect(0, 3, 5, size.height - 3),
                                           cv::Rect(12, 3, size.width - 12, size.height - 3),
                                           cv::Rect(5, 7, 7, size.height - 7)};
    for (const cv::Rect& r : regions) parts.add_to(got, r, frame);
    EXPECT_EQ(cv::norm(expected, got, cv::NORM_INF), 0.0) << size;
    // A region alone changes only its pixels.
    PixelNoise one(2.0, 9);
    const std::uint64_t f1 = one.take_frame(untouched);
    cv::Mat before = untouched.clone();
    one.add_to(untouched, cv::Rect(5, 3, 7, 4), f1);
    cv::Mat outside = cv::Mat::ones(size, CV_8UC1);
    outside(cv::Rect(5, 3, 7, 4)).setTo(0);
    cv::Mat diff;
    cv::absdiff(before, untouched, diff);
    EXPECT_GT(cv::norm(diff, cv::NORM_L1), 0.0);
    std::vector<cv::Mat> ch;
    cv::split(diff, ch);
    for (const cv::Mat& c : ch) EXPECT_EQ(cv::countNonZero(c & outside), 0);
    // Both streams go on in step: the next frames are equal.
    cv::Mat n1(size, CV_8UC3, cv::Scalar(128, 128, 128)), n2 = n1.clone();
    whole.add_to(n1);
    parts.add_to(n2);
    EXPECT_EQ(cv::norm(n1, n2, cv::NORM_INF), 0.0);
  }
}

// A keyed frame is a function of the seed and the key alone: frames drawn before it, from the
// sequence or under other keys, do not move it; other keys and seeds give other noise, of the
// same distribution (sigma within five standard errors).
TEST(PixelNoise, AKeyedFrameDependsOnlyOnTheSeedAndTheKey) {
  const cv::Mat grey(120, 160, CV_8UC3, cv::Scalar::all(128));
  auto noisy = [&](const PixelNoise& noise, std::uint64_t key) {
    cv::Mat image = grey.clone();
    noise.add_to(image, cv::Rect(0, 0, image.cols, image.rows), noise.keyed_frame(key));
    return image;
  };
  PixelNoise fresh(3.0, 7), used(3.0, 7), other_seed(3.0, 8);
  for (int k = 0; k < 5; ++k) {
    cv::Mat scratch = grey.clone();
    used.add_to(scratch);
  }
  const cv::Mat a = noisy(fresh, 41);
  EXPECT_EQ(cv::norm(a, noisy(used, 41), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, noisy(fresh, 42), cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(a, noisy(other_seed, 41), cv::NORM_L1), 0.0);
  cv::Mat diff;
  a.convertTo(diff, CV_64F);
  diff -= cv::Scalar::all(128);
  const double n = double(diff.total() * diff.channels());
  const double sigma = std::sqrt(diff.dot(diff) / n);
  EXPECT_NEAR(sigma, 3.0, 5 * 3.0 / std::sqrt(2 * n));
}

}  // namespace
}  // namespace vbc::sim
