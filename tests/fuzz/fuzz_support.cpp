#include "fuzz_support.hpp"

#include <stdlib.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <spdlog/spdlog.h>

namespace vbc::fuzz {

void quiet_libraries() {
  // Before any OpenCV call reads them (the FFmpeg one is read when a capture opens).
  ::setenv("OPENCV_LOG_LEVEL", "SILENT", 1);
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 1);
  ::setenv("OPENCV_TEMP_PATH", scratch_dir().c_str(), 1);  // imdecode's temporary files
  ::setenv("OMP_NUM_THREADS", "1", 1);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  cv::setNumThreads(1);
  // vbc logs warnings (e.g. distortion it approximates) through spdlog's default logger.
  spdlog::set_level(spdlog::level::off);
}

}  // namespace vbc::fuzz
