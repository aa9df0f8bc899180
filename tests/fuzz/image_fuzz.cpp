// Images through vbc::app::FrameSource (vbc detect, run on an image): its checks, then
// cv::imread (Debian's OpenCV and codecs, uninstrumented: nearly blind to the fuzzer), then
// to_grey, what the detector takes. imread picks the decoder by content, not by name, so one
// extension serves every format. Documented: std::invalid_argument.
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
  const auto path = vbc::fuzz::write_input("frame.png", data, size);
  try {
    vbc::app::FrameSource frames(path);
    cv::Mat bgr;
    std::string source;
    while (frames.next(&bgr, &source)) (void)vbc::app::to_grey(bgr);
  } catch (const std::invalid_argument&) {
    // The documented rejection of an unreadable image.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
