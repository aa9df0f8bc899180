#include "vbc/app/io/frame_source.hpp"

#include "vbc/app/io/image_header.hpp"

#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <visp3/core/vpImageConvert.h>

namespace vbc::app {

void check_frame_size(const cv::Mat& frame, unsigned width, unsigned height, std::size_t index,
                      const std::string& source) {
  if (width == 0 || (static_cast<unsigned>(frame.cols) == width && static_cast<unsigned>(frame.rows) == height)) {
    return;
  }
  throw std::invalid_argument("frame " + std::to_string(index) + " of '" + source + "' is " +
                              std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
                              " but the camera file is for " + std::to_string(width) + "x" +
                              std::to_string(height));
}

namespace fs = std::filesystem;

std::string lower_extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

const std::set<std::string>& image_extensions() {
  static const std::set<std::string> e = {".png", ".jpg", ".jpeg", ".pgm", ".ppm",
                                          ".pbm", ".bmp", ".tif", ".tiff", ".webp"};
  return e;
}

const std::set<std::string>& video_extensions() {
  static const std::set<std::string> e = {".mp4", ".avi", ".mov", ".mkv",
                                          ".webm", ".m4v", ".mpg", ".mpeg"};
  return e;
}

vpImage<unsigned char> to_grey(const cv::Mat& image) {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  vpImage<unsigned char> I;
  vpImageConvert::convert(grey, I);
  return I;
}

FrameSource::FrameSource(const fs::path& input) : input_(input) {
  std::error_code ec;
  if (!fs::exists(input, ec)) {
    throw std::invalid_argument("cannot read '" + input.string() + "': no such file or folder");
  }
  if (fs::is_directory(input, ec)) {
    for (const auto& entry : fs::directory_iterator(input)) {
      if (entry.is_regular_file() && image_extensions().count(lower_extension(entry.path()))) {
        images_.push_back(entry.path());
      }
    }
    std::sort(images_.begin(), images_.end(),
              [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
    if (images_.empty()) {
      throw std::invalid_argument("folder '" + input.string() +
                                  "' holds no image (.png, .jpg, .pgm, ...)");
    }
  } else if (video_extensions().count(lower_extension(input))) {
    ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
    video_ = std::make_unique<cv::VideoCapture>(input.string(), cv::CAP_FFMPEG);
    if (!video_->isOpened()) {
      throw std::invalid_argument("cannot open video '" + input.string() +
                                  "' (corrupt or unsupported)");
    }
    fps_ = video_->get(cv::CAP_PROP_FPS);
    const double count = video_->get(cv::CAP_PROP_FRAME_COUNT);
    total_ = count > 0 ? static_cast<std::size_t>(count) : 0;
  } else if (image_extensions().count(lower_extension(input))) {
    images_.push_back(input);
  } else {
    throw std::invalid_argument("cannot read '" + input.string() +
                                "': not an image, a folder or a video (by its extension)");
  }
  if (!video_) total_ = images_.size();
}

FrameSource::~FrameSource() = default;

bool FrameSource::is_single_image() const {
  return !video_ && images_.size() == 1 && !fs::is_directory(input_);
}

double FrameSource::fps() const { return fps_ > 0 && std::isfinite(fps_) ? fps_ : 10.0; }

bool FrameSource::next(cv::Mat* bgr, std::string* source) {
  if (video_) {
    if (!video_->read(*bgr) || bgr->empty()) {
      if (index_ == 0) {
        throw std::invalid_argument("cannot read video '" + input_.string() +
                                    "': no frame could be decoded (corrupt or unsupported)");
      }
      return false;
    }
    *source = input_.string();
  } else {
    if (index_ >= images_.size()) return false;
    const auto& file = images_[index_];
    std::error_code ec;
    if (fs::file_size(file, ec) == 0 || ec) {
      throw std::invalid_argument("cannot read image '" + file.string() + "': empty file");
    }
    check_declared_image_size(file);  // before the decoder allocates what the header asks for
    try {
      *bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {  // OpenCV's own size bounds throw instead of failing
      throw std::invalid_argument("cannot read image '" + file.string() + "': " + e.err);
    }
    if (bgr->empty()) {
      throw std::invalid_argument("cannot read image '" + file.string() + "': not a readable image");
    }
    *source = file.string();
  }
  ++index_;
  return true;
}

}  // namespace vbc::app
