#include "vbc/app/io/annotation_writer.hpp"

#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "vbc/app/io/frame_source.hpp"
#include "vbc/common/atomic_file.hpp"

namespace vbc::app {

namespace fs = std::filesystem;

AnnotationWriter::AnnotationWriter(fs::path target, bool single_image, double fps)
    : target_(std::move(target)), temp_(common::temporary_sibling(target_)), single_image_(single_image),
      fps_(fps) {
  const auto ext = lower_extension(target_);
  if (single_image_) {
    if (!image_extensions().count(ext)) {
      throw std::invalid_argument("--annotate '" + target_.string() +
                                  "': an image input needs an image file (.png, .jpg)");
    }
  } else if (ext != ".mp4" && ext != ".avi") {
    throw std::invalid_argument("--annotate '" + target_.string() +
                                "': a folder or video input needs a video file (.mp4 or .avi)");
  }
  if (target_.has_parent_path() && !fs::is_directory(target_.parent_path())) {
    throw std::invalid_argument("--annotate '" + target_.string() + "': folder '" +
                                target_.parent_path().string() + "' does not exist");
  }
}

AnnotationWriter::~AnnotationWriter() {
  if (committed_) return;
  if (video_) video_->release();
  std::error_code ec;
  fs::remove(temp_, ec);
}

void AnnotationWriter::write(const cv::Mat& frame) {
  if (single_image_) {
    if (!cv::imwrite(temp_.string(), frame)) {
      throw std::runtime_error("cannot write '" + target_.string() + "'");
    }
    return;
  }
  if (!video_) {
    const bool avi = lower_extension(target_) == ".avi";
    const int fourcc = avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                           : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
    size_ = frame.size();
    video_ = std::make_unique<cv::VideoWriter>(temp_.string(), fourcc, fps_, size_, true);
    if (!video_->isOpened()) {
      throw std::runtime_error("cannot write video '" + target_.string() + "'");
    }
  }
  if (frame.size() != size_) {
    throw std::invalid_argument("--annotate: frame of " + std::to_string(frame.cols) + "x" +
                                std::to_string(frame.rows) + " in a video of " +
                                std::to_string(size_.width) + "x" + std::to_string(size_.height));
  }
  video_->write(frame);
}

void AnnotationWriter::commit() {
  if (video_) video_->release();  // finalises the container
  common::commit_file(temp_, target_);
  committed_ = true;
}

}  // namespace vbc::app
