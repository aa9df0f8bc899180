#pragma once
/// @file
/// An annotated image or video (`vbc detect --annotate`, `vbc run`'s annotated.mp4), written
/// under a temporary name and renamed into place by commit(); removed if never committed.
/// Videos: .mp4 (mp4v) or .avi (MJPG), the size of the first frame.

#include <filesystem>
#include <memory>

#include <opencv2/core/mat.hpp>

namespace cv {
class VideoWriter;
}

namespace vbc::app {

class AnnotationWriter {
 public:
  /// @param[in] single_image  true: one image (extension .png, .jpg, ...); false: a video
  /// @throws std::invalid_argument for an extension that does not fit, or a missing folder.
  AnnotationWriter(std::filesystem::path target, bool single_image, double fps);
  ~AnnotationWriter();
  AnnotationWriter(const AnnotationWriter&) = delete;
  AnnotationWriter& operator=(const AnnotationWriter&) = delete;

  /// @throws std::runtime_error if the file cannot be written; std::invalid_argument for a
  /// frame of another size than the first.
  void write(const cv::Mat& frame);
  /// Finalises and renames into place. @throws std::runtime_error on failure.
  void commit();

 private:
  std::filesystem::path target_, temp_;
  bool single_image_;
  double fps_;
  std::unique_ptr<cv::VideoWriter> video_;
  cv::Size size_;
  bool committed_ = false;
};

}  // namespace vbc::app
