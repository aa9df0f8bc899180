#include "vbc/perception/tag_tracker.hpp"

#include <cmath>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tag_render.hpp"

namespace vbc::perception {
namespace {

using ::testing::HasSubstr;

constexpr double kSize = 0.06;
const vpCameraParameters kCam(600, 600, 320, 240);

// The tag's true pose in frame n: drifting right and rolling slowly, 0.5 m away.
vpHomogeneousMatrix truth(int n) {
  return vpHomogeneousMatrix(-0.06 + 0.003 * n, 0.01, 0.5, M_PI, 0, 0) *
         vpHomogeneousMatrix(0, 0, 0, 0.3, -0.2, 0.4 + 0.01 * n);
}

enum class Spoil { kNone, kBlur, kBar, kHidden };

// Frame n, spoiled so that the detector cannot decode the tag (the tests check it cannot).
vpImage<unsigned char> frame(int n, Spoil spoil) {
  auto image = internal::render_tags({{TagFamily::k36h11, 3, kSize, truth(n)}}, kCam, 640, 480,
                                     128, 20, 2);
  cv::Mat m(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1,
            image.bitmap);
  vpPoint centre(0, 0, 0);
  centre.project(truth(n));
  const int cu = static_cast<int>(kCam.get_u0() + kCam.get_px() * centre.get_x());
  const int cv_ = static_cast<int>(kCam.get_v0() + kCam.get_py() * centre.get_y());
  switch (spoil) {
    case Spoil::kNone: break;
    case Spoil::kBlur: cv::GaussianBlur(m, m, cv::Size(0, 0), 7.0); break;  // libapriltag decodes to ~5
    case Spoil::kBar:  // partial occlusion: a bar across the code, the corners stay visible
      cv::rectangle(m, cv::Rect(cu - 60, cv_ - 8, 120, 16), cv::Scalar(90), cv::FILLED);
      break;
    case Spoil::kHidden:  // full occlusion
      cv::rectangle(m, cv::Rect(cu - 80, cv_ - 80, 160, 160), cv::Scalar(90), cv::FILLED);
      break;
  }
  return image;
}

TagTracker make_tracker(int max_lost_frames) {
  TagTrackerConfig c;
  c.max_lost_frames = max_lost_frames;
  return TagTracker(c, kCam, [](TagFamily, int id) -> std::optional<double> {
    return id == 3 ? std::optional<double>(kSize) : std::nullopt;
  });
}

double translation_error(const vpHomogeneousMatrix& a, const vpHomogeneousMatrix& b) {
  return (a.getTranslationVector() - b.getTranslationVector()).frobeniusNorm();
}

TEST(TagTrackerConfig, ViolationsNameFieldValueAndRule) {
  TagTrackerConfig c;
  EXPECT_NO_THROW(c.validate());
  c.klt_window_px = 8;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "TagTrackerConfig::klt_window_px = 8. Violated constraint: odd and >= 5");
  }
  c = {};
  c.max_lost_frames = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.max_tracked_reprojection_px = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(TagTracker, KeepsTheTagThroughBlurAndOcclusionAndLosesItWhenHidden) {
  TagDetector detector;
  auto tracker = make_tracker(10);
  // frames 0-5 clean, 6-8 blurred, 9-11 clean, 12-14 barred, 15-17 clean, 18-19 hidden.
  const auto spoil = [](int n) {
    if (n >= 6 && n <= 8) return Spoil::kBlur;
    if (n >= 12 && n <= 14) return Spoil::kBar;
    if (n >= 18) return Spoil::kHidden;
    return Spoil::kNone;
  };
  double worst_t = 0.0, worst_r = 0.0;
  bool lost_reported = false;
  for (int n = 0; n < 20; ++n) {
    const auto image = frame(n, spoil(n));
    const auto detections = detector.detect(image);
    const auto result = tracker.update(image, detections);
    if (spoil(n) == Spoil::kNone) {
      ASSERT_EQ(detections.size(), 1u) << "frame " << n;
      ASSERT_EQ(result.tags.size(), 1u);
      EXPECT_FALSE(result.tags[0].tracked);
      EXPECT_EQ(result.tags[0].frames_since_detection, 0);
      EXPECT_TRUE(result.lost.empty());
      continue;
    }
    // The spoiled frames really defeat the detector.
    ASSERT_TRUE(detections.empty()) << "frame " << n << " should not be decodable";
    if (spoil(n) == Spoil::kHidden) {
      EXPECT_TRUE(result.tags.empty()) << "frame " << n;
      if (n == 18) {
        ASSERT_EQ(result.lost.size(), 1u) << "lost as soon as hidden";
        EXPECT_EQ(result.lost[0].second, 3);
        lost_reported = true;
      } else {
        EXPECT_TRUE(result.lost.empty()) << "reported lost once";
      }
      continue;
    }
    ASSERT_EQ(result.tags.size(), 1u) << "frame " << n;
    const auto& tag = result.tags[0];
    EXPECT_TRUE(tag.tracked);
    EXPECT_EQ(tag.id, 3);
    ASSERT_TRUE(tag.pose.has_value());
    const double et = translation_error(tag.pose->c_M_t, truth(n));
    const double er = rotation_distance_rad(tag.pose->c_M_t, truth(n));
    worst_t = std::max(worst_t, et);
    worst_r = std::max(worst_r, er);
    // The stated accuracy of a tracked pose: 5 mm and 0.05 rad.
    EXPECT_LT(et, 0.005) << "frame " << n;
    EXPECT_LT(er, 0.05) << "frame " << n;
  }
  EXPECT_TRUE(lost_reported);
  RecordProperty("worst_tracked_error", std::to_string(worst_t) + " m, " + std::to_string(worst_r) +
                                            " rad");
}

TEST(TagTracker, ReportsLostAfterMaxLostFramesAndRedetects) {
  TagDetector detector;
  auto tracker = make_tracker(3);
  // Frames 0-2 clean, 3-9 barred (longer than 3 frames), 10-11 clean.
  for (int n = 0; n < 12; ++n) {
    const bool barred = n >= 3 && n <= 9;
    const auto image = frame(n, barred ? Spoil::kBar : Spoil::kNone);
    const auto detections = detector.detect(image);
    const auto result = tracker.update(image, detections);
    if (n >= 3 && n <= 5) {
      ASSERT_EQ(result.tags.size(), 1u) << "frame " << n;
      EXPECT_TRUE(result.tags[0].tracked);
      EXPECT_EQ(result.tags[0].frames_since_detection, n - 2);
    } else if (n == 6) {
      EXPECT_TRUE(result.tags.empty());
      ASSERT_EQ(result.lost.size(), 1u) << "lost on the 4th undetected frame";
    } else if (n > 6 && n <= 9) {
      EXPECT_TRUE(result.tags.empty());
      EXPECT_TRUE(result.lost.empty());
    } else {
      ASSERT_EQ(result.tags.size(), 1u) << "frame " << n;
      EXPECT_FALSE(result.tags[0].tracked) << "re-detected at frame " << n;
    }
  }
}

TEST(TagTracker, ZeroLostFramesDisablesTracking) {
  TagDetector detector;
  auto tracker = make_tracker(0);
  auto image = frame(0, Spoil::kNone);
  ASSERT_EQ(tracker.update(image, detector.detect(image)).tags.size(), 1u);
  image = frame(1, Spoil::kBar);
  const auto result = tracker.update(image, detector.detect(image));
  EXPECT_TRUE(result.tags.empty());
  EXPECT_EQ(result.lost.size(), 1u);
}

TEST(TagTracker, WithoutIntrinsicsTracksCornersOnly) {
  TagDetector detector;
  TagTracker tracker(TagTrackerConfig{}, std::nullopt, {});
  auto image = frame(0, Spoil::kNone);
  auto result = tracker.update(image, detector.detect(image));
  ASSERT_EQ(result.tags.size(), 1u);
  EXPECT_FALSE(result.tags[0].pose.has_value());
  image = frame(1, Spoil::kBar);
  result = tracker.update(image, detector.detect(image));
  ASSERT_EQ(result.tags.size(), 1u);
  EXPECT_TRUE(result.tags[0].tracked);
}

TEST(TagTracker, RejectsAFrameOfAnotherSize) {
  auto tracker = make_tracker(5);
  tracker.update(vpImage<unsigned char>(480, 640, 0), {});
  try {
    tracker.update(vpImage<unsigned char>(240, 320, 0), {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("frame size changed from 640x480 to 320x240"));
  }
  EXPECT_THROW(tracker.update(vpImage<unsigned char>(), {}), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::perception
