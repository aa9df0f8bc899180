// check_frame_size: a frame of another size than the camera file's is refused, naming both.

#include "vbc/app/frame_source.hpp"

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

}  // namespace
}  // namespace vbc::app
