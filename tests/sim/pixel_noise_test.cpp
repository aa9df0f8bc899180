#include "vbc/sim/pixel_noise.hpp"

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

}  // namespace
}  // namespace vbc::sim
