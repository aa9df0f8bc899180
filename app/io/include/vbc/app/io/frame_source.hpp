#pragma once
/// @file
/// Frames of an image, a folder of images (sorted by name) or a video, as BGR, for the
/// subcommands that read recorded input (`vbc detect`, `vbc run`). Videos are decoded by
/// OpenCV's FFmpeg backend with FFmpeg's own console messages off (set OPENCV_FFMPEG_LOGLEVEL
/// to see them): a corrupt file gives one clear error, not the decoders' diagnostics.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <visp3/core/vpImage.h>

namespace cv {
class VideoCapture;
}

namespace vbc::app {

/// Lower-case extension with its dot (".mp4").
std::string lower_extension(const std::filesystem::path& p);
/// Extensions read as images, and as videos.
const std::set<std::string>& image_extensions();
const std::set<std::string>& video_extensions();

/// @throws std::invalid_argument "frame N of 'SOURCE' is WxH but the camera file is for WxH"
/// when `frame` differs from the camera file's image size (width 0: the file gives none).
void check_frame_size(const cv::Mat& frame, unsigned width, unsigned height, std::size_t index,
                      const std::string& source);

/// A BGR (or already grey) frame as the grey image the tag detector takes.
vpImage<unsigned char> to_grey(const cv::Mat& image);

class FrameSource {
 public:
  /// @throws std::invalid_argument naming `input` when it is missing, an empty folder, a video
  /// that cannot be opened, or of an unknown extension.
  explicit FrameSource(const std::filesystem::path& input);
  ~FrameSource();
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;

  bool is_single_image() const;
  bool is_video() const { return video_ != nullptr; }
  /// Frames per second of a video (10 when it does not say, and for images).
  double fps() const;
  /// Number of frames, 0 when the container does not say.
  std::size_t total() const { return total_; }

  /// The next frame, or false at the end. @throws std::invalid_argument for an unreadable one,
  /// an image whose header declares more than kMaxImagePixels (image_header.hpp), or a video of
  /// which not even the first frame decodes.
  bool next(cv::Mat* bgr, std::string* source);

 private:
  std::filesystem::path input_;
  std::vector<std::filesystem::path> images_;
  std::unique_ptr<cv::VideoCapture> video_;
  double fps_ = 0.0;
  std::size_t total_ = 0;
  std::size_t index_ = 0;
};

}  // namespace vbc::app
