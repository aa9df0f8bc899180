// The window of a held object follows the object's motion in the image (a textured box carried
// across a textured table), keeping its size and its offset from the object.

#include "vbc/app/video/held_object_tracker.hpp"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace vbc::app {
namespace {

cv::Mat noise_texture(cv::Size size, unsigned seed) {
  cv::Mat m(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 60, 200);
  cv::GaussianBlur(m, m, cv::Size(0, 0), 3);
  return m;
}

// The table, with the object (a patch of its own texture) at `at`.
cv::Mat frame_with_object(const cv::Mat& table, const cv::Mat& object, cv::Point at) {
  cv::Mat f = table.clone();
  object.copyTo(f(cv::Rect(at, object.size())));
  return f;
}

TEST(HeldObjectTracker, TheWindowFollowsTheCarriedObject) {
  const cv::Mat table = noise_texture({640, 480}, 1);
  cv::Mat object = noise_texture({40, 40}, 2);
  cv::rectangle(object, cv::Rect(4, 4, 32, 32), cv::Scalar(20, 20, 230), 3);
  const cv::Point start(300, 260);
  const cv::Rect box(start, object.size());
  const cv::Rect window(start.x - 30, start.y - 50, 100, 100);  // taller above: the window's own offset
  HeldObjectTracker tracker;
  EXPECT_FALSE(tracker.active());
  tracker.start(frame_with_object(table, object, start), box, window);
  ASSERT_TRUE(tracker.active());
  for (int k = 1; k <= 40; ++k) {  // lifted up, then carried left: 3 px per frame
    const cv::Point at = k <= 20 ? start + cv::Point(0, -3 * k) : start + cv::Point(-3 * (k - 20), -60);
    const auto w = tracker.update(frame_with_object(table, object, at));
    ASSERT_TRUE(w) << "frame " << k;
    EXPECT_NEAR(w->x, window.x + (at.x - start.x), 3) << "frame " << k;
    EXPECT_NEAR(w->y, window.y + (at.y - start.y), 3) << "frame " << k;
    EXPECT_EQ(w->size(), window.size());
  }
  tracker.stop();
  EXPECT_FALSE(tracker.update(table));
}

TEST(HeldObjectTracker, AWindowStandingOnTheTableFollowsTheColumnsAlone) {
  const cv::Mat table = noise_texture({640, 480}, 4);
  cv::Mat object = noise_texture({40, 40}, 5);
  cv::rectangle(object, cv::Rect(4, 4, 32, 32), cv::Scalar(230, 20, 20), 3);
  const cv::Point start(300, 300);
  const cv::Rect window(start.x - 30, start.y - 200, 100, 250);
  HeldObjectTracker tracker;
  tracker.start(frame_with_object(table, object, start), cv::Rect(start, object.size()), window, false);
  for (int k = 1; k <= 40; ++k) {  // lifted, then carried right
    const cv::Point at = k <= 20 ? start + cv::Point(0, -3 * k) : start + cv::Point(3 * (k - 20), -60);
    const auto w = tracker.update(frame_with_object(table, object, at));
    ASSERT_TRUE(w) << "frame " << k;
    EXPECT_NEAR(w->x, window.x + (at.x - start.x), 3) << "frame " << k;
    EXPECT_EQ(w->y, window.y) << "frame " << k;
    EXPECT_EQ(w->size(), window.size());
  }
}

TEST(HeldObjectTracker, ABoxOutsideTheFrameStartsNothing) {
  const cv::Mat table = noise_texture({320, 240}, 3);
  HeldObjectTracker tracker;
  tracker.start(table, cv::Rect(400, 300, 20, 20), cv::Rect(390, 290, 40, 40));
  EXPECT_FALSE(tracker.active());
  EXPECT_FALSE(tracker.update(table));
}

}  // namespace
}  // namespace vbc::app
