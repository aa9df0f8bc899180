// The servo error plot: each panel draws its curve where the servo ran and leaves gaps where
// it did not; the summary statistics of grasp errors against values computed by hand.

#include "vbc/app/io/servo_plot.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace vbc::app {
namespace {

// Pixels of exactly this BGR colour in rows [y0, y1) of the image.
int count_colour(const cv::Mat& img, cv::Vec3b bgr, int y0, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < img.cols; ++x) n += img.at<cv::Vec3b>(y, x) == bgr;
  }
  return n;
}

std::vector<ServoTraceSample> decay(bool servoing) {
  std::vector<ServoTraceSample> trace;
  for (int i = 0; i < 300; ++i) {
    const double t = i / 30.0;
    const double e = std::exp(-t);
    trace.push_back({t, i < 150 ? control::Phase::kApproach : control::Phase::kPreGrasp, servoing,
                     e * e, 0.1 * e, 0.2 * e});
  }
  return trace;
}

// The panels' curve colours (servo_plot.cpp): feature error blue, position green, rotation red.
const cv::Vec3b kFeature(160, 60, 20), kPosition(30, 120, 30), kRotation(30, 30, 190);

TEST(ServoPlot, EachPanelDrawsItsCurveInItsThird) {
  const cv::Mat img = draw_servo_plot(decay(true), "test");
  ASSERT_EQ(img.size(), cv::Size(960, 720));
  const int third = img.rows / 3;
  EXPECT_GT(count_colour(img, kFeature, 0, third), 200);
  EXPECT_EQ(count_colour(img, kFeature, third, img.rows), 0);
  EXPECT_GT(count_colour(img, kPosition, third, 2 * third), 200);
  EXPECT_GT(count_colour(img, kRotation, 2 * third, img.rows), 200);
}

TEST(ServoPlot, NoCurveWhereTheServoDidNotRun) {
  const cv::Mat img = draw_servo_plot(decay(false), "test");
  for (const cv::Vec3b c : {kFeature, kPosition, kRotation}) {
    EXPECT_EQ(count_colour(img, c, 0, img.rows), 0);
  }
  EXPECT_EQ(draw_servo_plot({}, "empty").size(), cv::Size(960, 720));
}

TEST(ErrorSummary, MatchesHandComputedStatistics) {
  std::vector<double> v;
  for (int i = 1; i <= 20; ++i) v.push_back(i);  // 1..20
  const ErrorSummary s = summarize(v);
  EXPECT_EQ(s.count, 20u);
  EXPECT_DOUBLE_EQ(s.mean, 10.5);
  EXPECT_DOUBLE_EQ(s.median, 10.5);
  EXPECT_DOUBLE_EQ(s.p95, 19);  // nearest rank: ceil(0.95 * 20) = 19th
  EXPECT_DOUBLE_EQ(s.max, 20);
  EXPECT_EQ(summarize({}).count, 0u);
}

}  // namespace
}  // namespace vbc::app
