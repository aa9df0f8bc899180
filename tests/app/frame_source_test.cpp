// check_frame_size: a frame of another size than the camera file's is refused, naming both.
// to_grey: BGR to the detector's grey image with the BT.601 luma weights.

#include "vbc/app/io/frame_source.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vbc::app {
namespace {

TEST(FrameSize, MismatchNamesTheFrameTheSourceAndBothSizes) {
  const cv::Mat frame(240, 320, CV_8UC3);
  EXPECT_NO_THROW(check_frame_size(frame, 320, 240, 0, "v.mp4"));
  EXPECT_NO_THROW(check_frame_size(frame, 0, 0, 0, "v.mp4"));  // the file gives no size
  EXPECT_THAT([&] { check_frame_size(frame, 640, 480, 7, "v.mp4"); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::StrEq(
                  "frame 7 of 'v.mp4' is 320x240 but the camera file is for 640x480")));
}

TEST(ToGrey, Bt601LumaOfBgrAndGreyUnchanged) {
  cv::Mat bgr(2, 3, CV_8UC3);
  bgr.col(0).setTo(cv::Scalar(255, 0, 0));  // blue: 0.114
  bgr.col(1).setTo(cv::Scalar(0, 255, 0));  // green: 0.587
  bgr.col(2).setTo(cv::Scalar(0, 0, 255));  // red: 0.299
  const vpImage<unsigned char> g = to_grey(bgr);
  ASSERT_EQ(g.getWidth(), 3U);
  ASSERT_EQ(g.getHeight(), 2U);
  EXPECT_NEAR(g[1][0], 0.114 * 255, 1.0);
  EXPECT_NEAR(g[1][1], 0.587 * 255, 1.0);
  EXPECT_NEAR(g[1][2], 0.299 * 255, 1.0);
  const cv::Mat grey(2, 2, CV_8UC1, cv::Scalar(77));
  EXPECT_EQ(to_grey(grey)[1][1], 77);
}

}  // namespace
}  // namespace vbc::app
