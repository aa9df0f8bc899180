// Videos through vbc::app::FrameSource (vbc detect, run, replay on a video): cv::VideoCapture
// with the FFmpeg backend (Debian's OpenCV and FFmpeg, uninstrumented: nearly blind to the
// fuzzer), every frame read and made grey as the detector takes it. FFmpeg probes the content,
// so one extension serves every container. Documented: std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <opencv2/core/mat.hpp>

#include "fuzz_support.hpp"
#include "vbc/app/io/frame_source.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vbc::fuzz::write_input("frame.mp4", data, size);
  try {
    vbc::app::FrameSource frames(path);
    cv::Mat bgr;
    std::string source;
    while (frames.next(&bgr, &source)) (void)vbc::app::to_grey(bgr);
  } catch (const std::invalid_argument&) {
    // The documented rejection of an unreadable video.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
